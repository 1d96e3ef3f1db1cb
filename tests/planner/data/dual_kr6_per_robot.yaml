# Test scene: the paper's setting (eqs. 1-9 only) on the shipped phantom, robots and tools, so
# that the planner tests do not change whenever the shipped default scene is tuned. Like
# data/scenes/phantom_dual_kr6.yaml (same robots, tools, bases, bounds, patient, trajectories,
# environment), but with one tool roll per robot (6 variables: x, y per robot, then one roll per
# robot) and without the clearance term (k_clearance 0). Paths are relative to this file.
name: Phantom A, dual KR6, per-robot roll (test)
robots:
  - name: guide
    urdf: ../../../data/robots/kuka_kr6r900sixx.urdf
    tool: ../../../data/tools/guide_tube.yaml
    role: guide
    base: {z: 0.8, yaw_deg: 90}        # cart on the -y side, facing the head
    bounds: {x: [-0.9, -0.15], y: [-1.2, -0.45]}  # head end and beside it, clear of the table
    posture: auto
  - name: instrument
    urdf: ../../../data/robots/kuka_kr6r900sixx.urdf
    tool: ../../../data/tools/drill.yaml
    role: insert
    base: {z: 1.0, yaw_deg: -90}       # cart on the +y side, facing the head
    bounds: {x: [-0.9, 0.1], y: [0.45, 1.2]}
    posture: auto
patient:
  # Phantom frame P at the centre of the head (radius 90 mm), head resting at table height.
  X_WP: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 15]}
trajectories:                        # in P, metres; depth = |target - entry|
  - {name: T1, entry: [0.0252, 0.0177, 0.0846], target: [0.0162, 0.0090, 0.0629]}     # 25 mm
  - {name: T2, entry: [0.0395, -0.0332, 0.0737], target: [0.0196, -0.0282, 0.0454]}   # 35 mm
  - {name: T3, entry: [-0.0111, 0.0627, 0.0636], target: [0.0063, 0.0341, 0.0336]}    # 45 mm
  - {name: T4, entry: [-0.0423, 0.0154, 0.0779], target: [-0.0328, 0.0110, 0.0498]}   # 30 mm
  - {name: T5, entry: [-0.0345, -0.0597, 0.0579], target: [-0.0251, -0.0398, 0.0244]} # 40 mm
  - {name: T6, entry: [0.0116, 0.0202, 0.0869], target: [0.0189, 0.0151, 0.0175]}     # 70 mm
  - {name: T7, entry: [0.0100, -0.0570, 0.0689], target: [0.0136, -0.0132, -0.0096]}  # 90 mm
  - {name: T8, entry: [0.0693, 0.0252, 0.0516], target: [-0.0247, 0.0034, -0.0011]}   # 110 mm
  - {name: T9, entry: [-0.0332, 0.0395, 0.0737], target: [-0.0040, 0.0058, 0.0337]}   # 60 mm
  - {name: T10, entry: [-0.0598, -0.0218, 0.0636], target: [0.0041, -0.0009, -0.0104]} # 100 mm
# The paper's weights (eq. 8) and nothing else: the clearance term off.
weights: {k1: 0.1, k2: 0.6, k3: 0.3, k_clearance: 0}
bounds: {x: [-1.2, 1.2], y: [-1.2, 1.2]}
options: {solver: auto, starts: 8, seed: 1, roll: per-robot}
environment:
  - {name: head, sphere: {radius: 0.09}, pose: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 0]}}
  - {name: table, box: {size: [1.9, 0.55, 0.06]}, pose: {xyz: [1.06, 0.0, 0.97], rpy_deg: [0, 0, 0]}}
allowed_contacts:
  - [guide/tool, head]
  - [instrument/tool, head]
  - [instrument/tool, guide/tool]
