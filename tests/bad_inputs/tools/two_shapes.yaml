name: two shapes
tcp: {xyz: [0, 0, 0.1]}
geometry:
  - {sphere: {radius: 0.01}, box: {size: [0.01, 0.01, 0.01]}}
