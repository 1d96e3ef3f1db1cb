name: nan tcp
tcp: {xyz: [0, .nan, 0.1], rpy_deg: [0, 0, 0]}
