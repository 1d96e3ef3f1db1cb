# A robot mix no shipped scene has: an ABB IRB120 holds the guide tube, a KUKA KR6 R700 drives
# the drill, around a head tilted about two axes (6 trajectories). Seed 3: its 8 screened starts
# polish better than the basin the hops move them to, which the planner must notice.
name: IRB120 guide + KR6 R700 instrument, tilted head
robots:
  - name: guide
    urdf: ../../../data/robots/abb_irb120.urdf
    tool: ../../../data/tools/guide_tube.yaml
    role: guide
    base: {z: 0.75, yaw_deg: 90}
    bounds: {x: [-0.7, 0.2], y: [-0.9, -0.25]}
  - name: instrument
    urdf: ../../../data/robots/kuka_kr6r700sixx.urdf
    tool: ../../../data/tools/drill.yaml
    role: insert
    base: {z: 0.8, yaw_deg: -90}
    bounds: {x: [-0.8, 0.3], y: [0.3, 1.1]}
patient:
  X_WP: {xyz: [0.05, -0.02, 1.0], rpy_deg: [10, -8, 45]}
trajectories:
  - {name: A, entry: [0.03, 0.02, 0.08], target: [0.01, 0.01, 0.04]}
  - {name: B, entry: [-0.04, 0.03, 0.075], target: [-0.02, 0.0, 0.02]}
  - {name: C, entry: [0.0, -0.05, 0.07], target: [0.005, -0.01, -0.01]}
  - {name: D, entry: [0.05, -0.02, 0.06], target: [0.0, 0.0, 0.0]}
  - {name: E, entry: [-0.02, -0.04, 0.08], target: [-0.01, -0.02, 0.03]}
  - {name: F, entry: [0.02, 0.05, 0.07], target: [0.0, 0.01, -0.03]}
weights: {k1: 0.1, k2: 0.6, k3: 0.3, k_clearance: 100, clearance_margin: 0.02}
bounds: {x: [-1.2, 1.2], y: [-1.2, 1.2]}
options: {starts: 8, seed: 3, roll: per-trajectory}
environment:
  - {name: head, sphere: {radius: 0.09}, pose: {xyz: [0.05, -0.02, 1.0], rpy_deg: [0, 0, 0]}}
allowed_contacts:
  - [guide/tool, head]
  - [instrument/tool, head]
  - [instrument/tool, guide/tool]
