name: tcp wrong length
tcp: {xyz: [0, 0.1]}
