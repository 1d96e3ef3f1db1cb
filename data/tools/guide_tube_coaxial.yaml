# Guide tube mounted coaxially on the flange: the tube's axis is tool0's z, so the robot's wrist
# centre lies on the trajectory axis, 0.18 m behind the tube tip (0.10 m of tube and adapter,
# then the KR6's 0.08 m from flange to wrist centre), and the tool roll turns only the last
# joint. A variant of guide_tube.yaml (mounted across the flange) for the studies of what the
# mounting does to the separation criterion (docs/studies.md; data/scenes/paper_ronna_coaxial.yaml).
# Format: docs/tool-format.md. Frames: the chain's tip link (tool0, z out of the flange); metres
# and degrees.
name: guide tube (coaxial)
# TCP at the tube tip, z along the tube (the approach axis, into the patient): tool0's +z. The
# TCP x axis is tool0's x.
tcp: {xyz: [0, 0, 0.10], rpy_deg: [0, 0, 0]}
geometry:
  # Adapter plate on the flange, 0 .. 0.02 m.
  - {cylinder: {radius: 0.035, length: 0.02}, pose: {xyz: [0, 0, 0.01], rpy_deg: [0, 0, 0]}}
  # Tube, 80 mm long, from the plate (z = 0.02) to the tip (z = 0.10).
  - {cylinder: {radius: 0.012, length: 0.08}, pose: {xyz: [0, 0, 0.06], rpy_deg: [0, 0, 0]}}
