# Drill for the insertion robot: it drives the bit linearly from the entry point to the target
# through the guide tube. The bit is long enough to pass the tube (0.08 m) and reach targets
# 0.12 m deep. Format: docs/tool-format.md. Frames: the chain's tip link (tool0, z out of the
# flange); metres and degrees.
name: drill
# TCP at the bit tip, z along the bit (the approach axis, into the patient).
tcp: {xyz: [0, 0, 0.345], rpy_deg: [0, 0, 0]}
geometry:
  # Mounting bracket on the flange, 0 .. 0.015 m.
  - {box: {size: [0.08, 0.08, 0.015]}, pose: {xyz: [0, 0, 0.0075], rpy_deg: [0, 0, 0]}}
  # Motor body, 0.015 .. 0.125 m.
  - {cylinder: {radius: 0.03, length: 0.11}, pose: {xyz: [0, 0, 0.07], rpy_deg: [0, 0, 0]}}
  # Chuck, 0.125 .. 0.145 m.
  - {cylinder: {radius: 0.01, length: 0.02}, pose: {xyz: [0, 0, 0.135], rpy_deg: [0, 0, 0]}}
  # Bit, 0.145 .. 0.345 m; thin enough to pass through the guide tube.
  - {cylinder: {radius: 0.0015, length: 0.2}, pose: {xyz: [0, 0, 0.245], rpy_deg: [0, 0, 0]}}
