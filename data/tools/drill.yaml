# Drill for the insertion robot: it drives the bit linearly from the entry point to the target
# through the guide tube. Mounted across the flange like the guide tube (axis along tool0's x,
# 0.10 m out from the flange face), so that the wrist stays 0.18 m beside the trajectory axis and
# the tool roll decides on which side of the axis the arm works. The bit (0.22 m) passes the tube
# (0.08 m) and reaches targets 0.12 m deep with the chuck still clear of the tube.
# Format: docs/tool-format.md. Frames: the chain's tip link (tool0, z out of the flange); metres
# and degrees.
name: drill
# TCP at the bit tip, z along the bit (the approach axis, into the patient): tool0's +x. The TCP
# x axis is tool0's -z, pointing from the axis back to the flange.
tcp: {xyz: [0.30, 0, 0.10], rpy_deg: [0, 90, 0]}
geometry:
  # Bracket from the flange to the motor, 0 .. 0.07 m.
  - {box: {size: [0.05, 0.05, 0.07]}, pose: {xyz: [0, 0, 0.035], rpy_deg: [0, 0, 0]}}
  # Motor body along x, -0.05 .. 0.06 m.
  - {cylinder: {radius: 0.03, length: 0.11}, pose: {xyz: [0.005, 0, 0.10], rpy_deg: [0, 90, 0]}}
  # Chuck, 0.06 .. 0.08 m.
  - {cylinder: {radius: 0.01, length: 0.02}, pose: {xyz: [0.07, 0, 0.10], rpy_deg: [0, 90, 0]}}
  # Bit, 0.08 .. 0.30 m; thin enough to pass through the guide tube.
  - {cylinder: {radius: 0.0015, length: 0.22}, pose: {xyz: [0.19, 0, 0.10], rpy_deg: [0, 90, 0]}}
