name: huge tcp
tcp: {xyz: [0, 0, 1.0e+300], rpy_deg: [0, 0, 0]}
