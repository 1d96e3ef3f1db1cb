name: inf rpy
tcp: {xyz: [0, 0, 0.1], rpy_deg: [0, 0, -.inf]}
