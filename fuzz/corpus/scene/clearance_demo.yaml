# Clearance demo: where the paper's J5 separation is not enough. Two KUKA KR6 R900 sixx on carts
# at the head phantom of the default scene, three of its trajectories. Format:
# docs/scene-format.md; what the verification checks: docs/verification.md.
#
# Planned with the J5 separation alone (weights.k_clearance = 0), the optimizer keeps the two
# wrist centres apart but lays the guide's forearm (guide/link_4) across the drill
# (instrument/tool): T4 and T6 collide, by centimetres on T6. With the clearance term on (as
# below) it turns the tools and moves the guide so that every link keeps >= 14 mm on every
# trajectory, and all three execute. tests/planner/verify_test.cc plans it both ways.
name: Clearance demo, dual KR6
robots:
  - name: guide
    urdf: ../robots/kuka_kr6r900sixx.urdf
    tool: ../tools/guide_tube.yaml
    role: guide
    base: {z: 0.6, yaw_deg: 90}        # cart on the -y side, facing the head
    bounds: {x: [-0.9, 0.6], y: [-1.2, -0.45]}
    posture: auto
  - name: instrument
    urdf: ../robots/kuka_kr6r900sixx.urdf
    tool: ../tools/drill.yaml
    role: insert
    base: {z: 0.6, yaw_deg: -90}       # cart on the +y side, facing the head
    bounds: {x: [-0.9, 0.6], y: [0.45, 1.2]}
    posture: auto
patient:
  X_WP: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 15]}
trajectories:                        # in P, metres
  - {name: T2, entry: [0.0395, -0.0332, 0.0737], target: [0.0196, -0.0282, 0.0454]}   # 35 mm
  - {name: T4, entry: [-0.0423, 0.0154, 0.0779], target: [-0.0328, 0.0110, 0.0498]}  # 30 mm
  - {name: T6, entry: [0.0116, 0.0202, 0.0869], target: [0.0189, 0.0151, 0.0175]}    # 70 mm
# k_clearance weighs the clearance penalty: per trajectory and evaluated pose, the sum over body
# pairs of (max(0, clearance_margin - d) / clearance_margin)^2.
weights: {k1: 0.1, k2: 0.6, k3: 0.3, k_clearance: 1.0, clearance_margin: 0.02}
bounds: {x: [-1.2, 1.2], y: [-1.2, 1.2]}
options: {solver: auto, starts: 8, seed: 1, roll: per-robot}
environment:
  - {name: head, sphere: {radius: 0.09}, pose: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 0]}}
  - {name: table, box: {size: [1.9, 0.55, 0.06]}, pose: {xyz: [1.06, 0.0, 0.97], rpy_deg: [0, 0, 0]}}
allowed_contacts:
  - [guide/tool, head]
  - [instrument/tool, head]
  - [instrument/tool, guide/tool]
