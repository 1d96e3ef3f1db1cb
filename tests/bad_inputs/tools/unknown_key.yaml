name: unknown key
tcp: {xyz: [0, 0, 0.1]}
colour: red
