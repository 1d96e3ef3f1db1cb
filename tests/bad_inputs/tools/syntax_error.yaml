name: syntax error
tcp: {xyz: [0, 0, 0.1
