name: "tube ÿþ"
tcp: {xyz: [0, 0, 0.1]}
