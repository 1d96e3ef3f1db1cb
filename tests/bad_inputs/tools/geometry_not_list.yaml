name: geometry not a list
tcp: {xyz: [0, 0, 0.1]}
geometry: {sphere: {radius: 0.01}}
