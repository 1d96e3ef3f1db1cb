# Drill mounted coaxially on the flange: the bit's axis is tool0's z, so the robot's wrist centre
# lies on the trajectory axis, 0.43 m behind the bit tip (0.35 m of motor, chuck and bit, then the
# KR6's 0.08 m from flange to wrist centre), and the tool roll turns only the last joint. A
# variant of drill.yaml (mounted across the flange) for the studies of what the mounting does to
# the separation criterion (docs/studies.md; data/scenes/paper_ronna_coaxial.yaml).
# Format: docs/tool-format.md. Frames: the chain's tip link (tool0, z out of the flange); metres
# and degrees.
name: drill (coaxial)
# TCP at the bit tip, z along the bit (the approach axis, into the patient): tool0's +z. The TCP
# x axis is tool0's x.
tcp: {xyz: [0, 0, 0.35], rpy_deg: [0, 0, 0]}
geometry:
  # Motor body on the flange, 0 .. 0.11 m.
  - {cylinder: {radius: 0.03, length: 0.11}, pose: {xyz: [0, 0, 0.055], rpy_deg: [0, 0, 0]}}
  # Chuck, 0.11 .. 0.13 m.
  - {cylinder: {radius: 0.01, length: 0.02}, pose: {xyz: [0, 0, 0.12], rpy_deg: [0, 0, 0]}}
  # Bit, 0.13 .. 0.35 m; thin enough to pass through the guide tube.
  - {cylinder: {radius: 0.0015, length: 0.22}, pose: {xyz: [0, 0, 0.24], rpy_deg: [0, 0, 0]}}
