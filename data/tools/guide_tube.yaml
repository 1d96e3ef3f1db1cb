# Guide tube for the guide robot: it holds the tube tip at the trajectory's entry point while the
# instrument passes through it. The tube is mounted across the flange (its axis along tool0's x,
# 0.10 m out from the flange face), as on RONNA's guide robot, so that the robot's wrist stays
# 0.18 m to the side of the trajectory axis and the axis behind the tube is free for the
# instrument. Format: docs/tool-format.md. Frames: the chain's tip link (tool0, z out of the
# flange); metres and degrees.
name: guide tube
# TCP at the tube tip, z along the tube (the approach axis, into the patient): tool0's +x. The
# TCP x axis is then tool0's -z, pointing from the axis back to the flange, so at roll 0 the
# robot's wrist lies between the trajectory and the robot's base.
tcp: {xyz: [0.04, 0, 0.10], rpy_deg: [0, 90, 0]}
geometry:
  # Adapter plate on the flange, 0 .. 0.02 m.
  - {cylinder: {radius: 0.035, length: 0.02}, pose: {xyz: [0, 0, 0.01], rpy_deg: [0, 0, 0]}}
  # Holder from the plate to the tube, 0.02 .. 0.09 m.
  - {box: {size: [0.03, 0.03, 0.07]}, pose: {xyz: [0, 0, 0.055], rpy_deg: [0, 0, 0]}}
  # Tube, 80 mm long, from the tip (x = 0.04) back to x = -0.04.
  - {cylinder: {radius: 0.012, length: 0.08}, pose: {xyz: [0, 0, 0.10], rpy_deg: [0, 90, 0]}}
