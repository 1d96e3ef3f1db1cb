name: string radius
tcp: {xyz: [0, 0, 0.1]}
geometry:
  - {sphere: {radius: wide}}
