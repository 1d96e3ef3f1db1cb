# bad input: no tcp key
name: no tcp
geometry:
  - {sphere: {radius: 0.01}}
