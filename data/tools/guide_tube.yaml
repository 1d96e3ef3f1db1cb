# Guide tube for the guide robot: it holds the tube tip at the trajectory's entry point while the
# instrument passes through it. Format: docs/tool-format.md. Frames: the chain's tip link (tool0,
# z out of the flange); metres and degrees.
name: guide tube
# TCP at the tube tip, z along the tube (the approach axis, into the patient).
tcp: {xyz: [0, 0, 0.16], rpy_deg: [0, 0, 0]}
geometry:
  # Adapter plate on the flange, 0 .. 0.02 m.
  - {cylinder: {radius: 0.035, length: 0.02}, pose: {xyz: [0, 0, 0.01], rpy_deg: [0, 0, 0]}}
  # Tube, 0.02 .. 0.16 m.
  - {cylinder: {radius: 0.012, length: 0.14}, pose: {xyz: [0, 0, 0.09], rpy_deg: [0, 0, 0]}}
