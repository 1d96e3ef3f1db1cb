# The paper's problem (paper_ronna.yaml) in roboplace's default formulation: the full-link
# clearance term at its default weight (`k_clearance: 0` left out) and one tool roll per robot
# and trajectory (`roll: per-trajectory`) instead of the paper's one roll per robot.
# Everything else is paper_ronna.yaml's, whose comments say what comes from the paper
# (tests/planner/paper_scene_test.cc checks that the variants differ only as stated). The
# studies that run on it: docs/studies.md.
name: Paper problem (RONNA), dual KR6, clearance term, roll per trajectory
robots:
  - name: guide
    urdf: ../robots/kuka_kr6r900sixx.urdf
    tool: ../tools/guide_tube.yaml
    role: guide
    base: {z: 0.8, yaw_deg: 90}        # cart facing the head from -y
    start: {x: -0.6, y: -0.6}          # the initial guess of the paper's single search
    posture: auto
  - name: instrument
    urdf: ../robots/kuka_kr6r900sixx.urdf
    tool: ../tools/drill.yaml
    role: insert
    base: {z: 1.0, yaw_deg: -90}       # cart facing the head from +y
    start: {x: -0.6, y: 0.6}
    posture: auto
patient:
  # Phantom frame P at the centre of the head (radius 90 mm), head resting at table height.
  X_WP: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 15]}
trajectories:                        # in P, metres; depth = |target - entry|
  - {name: R01, entry: [0.0143, 0.0455, 0.0763], target: [0.0161, 0.0355, 0.0561]}  # 23 mm
  - {name: R02, entry: [0.0265, -0.0461, 0.0726], target: [0.0161, -0.0316, 0.0519]}  # 27 mm
  - {name: R03, entry: [0.0554, -0.0031, 0.0708], target: [0.0287, -0.0009, 0.0373]}  # 43 mm
  - {name: R04, entry: [-0.0091, 0.0146, 0.0883], target: [-0.0138, 0.0065, 0.0430]}  # 46 mm
  - {name: R05, entry: [-0.0575, -0.0044, 0.0691], target: [-0.0435, -0.0075, 0.0426]}  # 30 mm
  - {name: R06, entry: [0.0243, -0.0395, 0.0771], target: [0.0070, -0.0244, 0.0432]}  # 41 mm
  - {name: R07, entry: [0.0150, -0.0121, 0.0879], target: [0.0010, -0.0045, 0.0329]}  # 57 mm
  - {name: R08, entry: [0.0508, 0.0098, 0.0737], target: [0.0324, 0.0062, 0.0494]}  # 31 mm
  - {name: R09, entry: [-0.0269, -0.0511, 0.0690], target: [-0.0109, -0.0129, 0.0389]}  # 51 mm
  - {name: R10, entry: [0.0317, 0.0159, 0.0827], target: [0.0221, 0.0077, 0.0474]}  # 38 mm
  - {name: R11, entry: [0.0318, -0.0423, 0.0728], target: [0.0199, -0.0296, 0.0520]}  # 27 mm
  - {name: R12, entry: [0.0358, 0.0037, 0.0825], target: [0.0214, 0.0048, 0.0340]}  # 51 mm
  - {name: R13, entry: [-0.0351, -0.0227, 0.0797], target: [-0.0210, -0.0117, 0.0511]}  # 34 mm
  - {name: R14, entry: [0.0006, -0.0207, 0.0876], target: [-0.0039, -0.0151, 0.0564]}  # 32 mm
  - {name: R15, entry: [0.0406, 0.0034, 0.0802], target: [0.0257, 0.0060, 0.0559]}  # 29 mm
  - {name: R16, entry: [0.0487, 0.0173, 0.0737], target: [0.0344, 0.0122, 0.0603]}  # 20 mm
  - {name: R17, entry: [-0.0043, 0.0141, 0.0888], target: [-0.0044, 0.0090, 0.0655]}  # 24 mm
  - {name: R18, entry: [0.0378, -0.0238, 0.0782], target: [0.0146, -0.0027, 0.0319]}  # 56 mm
  - {name: R19, entry: [0.0027, 0.0536, 0.0722], target: [0.0063, 0.0378, 0.0498]}  # 28 mm
  - {name: R20, entry: [0.0256, -0.0470, 0.0724], target: [0.0138, -0.0277, 0.0472]}  # 34 mm
  - {name: R21, entry: [-0.0234, -0.0527, 0.0691], target: [-0.0117, -0.0402, 0.0502]}  # 25 mm
  - {name: R22, entry: [-0.0184, 0.0363, 0.0803], target: [-0.0081, 0.0133, 0.0323]}  # 54 mm
  - {name: R23, entry: [0.0107, -0.0006, 0.0894], target: [0.0053, -0.0045, 0.0365]}  # 53 mm
  - {name: R24, entry: [0.0132, -0.0374, 0.0808], target: [0.0081, -0.0262, 0.0579]}  # 26 mm
  - {name: R25, entry: [-0.0498, 0.0014, 0.0749], target: [-0.0384, 0.0046, 0.0529]}  # 25 mm
  - {name: R26, entry: [0.0360, 0.0291, 0.0772], target: [0.0234, 0.0180, 0.0497]}  # 32 mm
  - {name: R27, entry: [0.0176, -0.0127, 0.0873], target: [0.0121, -0.0084, 0.0616]}  # 27 mm
  - {name: R28, entry: [0.0110, 0.0426, 0.0785], target: [0.0040, 0.0160, 0.0289]}  # 57 mm
  - {name: R29, entry: [0.0449, 0.0060, 0.0778], target: [0.0275, -0.0008, 0.0557]}  # 29 mm
  - {name: R30, entry: [-0.0164, -0.0536, 0.0704], target: [-0.0094, -0.0291, 0.0266]}  # 51 mm
  - {name: R31, entry: [0.0241, 0.0273, 0.0823], target: [0.0157, 0.0189, 0.0586]}  # 26 mm
  - {name: R32, entry: [0.0353, 0.0047, 0.0826], target: [0.0072, 0.0111, 0.0317]}  # 59 mm
weights: {k1: 0.1, k2: 0.6, k3: 0.3}
bounds: {x: [-1.2, 0.1], y: [-1.2, 1.2]}
options: {solver: auto, starts: 8, seed: 1, roll: per-trajectory, planning_joint_margin_deg: 2}
environment:
  - {name: head, sphere: {radius: 0.09}, pose: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 0]}}
  - {name: table, box: {size: [1.9, 0.55, 0.06]}, pose: {xyz: [1.06, 0.0, 0.97], rpy_deg: [0, 0, 0]}}
allowed_contacts:
  - [guide/tool, head]
  - [instrument/tool, head]
  - [instrument/tool, guide/tool]
