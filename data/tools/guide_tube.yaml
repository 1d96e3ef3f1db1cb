# Guide tube for the guide robot: it holds the tube tip at the trajectory's entry point while the
# instrument passes through it. The tube is held by an arm beside the flange (as on RONNA's guide
# robot), so that its axis is free behind the tube for the instrument coming in along it.
# Format: docs/tool-format.md. Frames: the chain's tip link (tool0, z out of the flange); metres
# and degrees.
name: guide tube
# TCP at the tube tip, z along the tube (the approach axis, into the patient), 0.15 m beside the
# flange axis on tool0's -x side: at roll 0 the TCP x axis points towards the robot, so the
# flange stands between the trajectory and the robot.
tcp: {xyz: [-0.15, 0, 0.12], rpy_deg: [0, 0, 0]}
geometry:
  # Adapter plate on the flange, 0 .. 0.02 m.
  - {cylinder: {radius: 0.035, length: 0.02}, pose: {xyz: [0, 0, 0.01], rpy_deg: [0, 0, 0]}}
  # Arm from the flange to the tube, 0.02 .. 0.04 m.
  - {box: {size: [0.17, 0.03, 0.02]}, pose: {xyz: [-0.075, 0, 0.03], rpy_deg: [0, 0, 0]}}
  # Tube, 0.04 .. 0.12 m along the TCP axis.
  - {cylinder: {radius: 0.012, length: 0.08}, pose: {xyz: [-0.15, 0, 0.08], rpy_deg: [0, 0, 0]}}
