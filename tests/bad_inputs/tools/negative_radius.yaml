name: negative radius
tcp: {xyz: [0, 0, 0.1]}
geometry:
  - {cylinder: {radius: -0.01, length: 0.1}}
