name: zero box
tcp: {xyz: [0, 0, 0.1]}
geometry:
  - {box: {size: [0.02, 0, 0.02]}}
