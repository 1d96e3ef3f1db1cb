# Benchmark scene (BM_VendorScene): two vendor KR6 R900 and a vendor UR5 guide with their meshes,
# free on the floor, one roll per robot, default weights.
name: two KR6 + UR5
robots:
  - name: guide
    urdf: ../../../../shared/vendor-urdf/kuka_kr6_support/urdf/kr6r900sixx.urdf
    tool: ../../../data/tools/guide_tube.yaml
    role: guide
    base: {z: 0.8}
  - name: instrument
    urdf: ../../../../shared/vendor-urdf/kuka_kr6_support/urdf/kr6r900sixx.urdf
    tool: ../../../data/tools/drill.yaml
    role: insert
    base: {z: 1.0}
  - name: assistant
    urdf: ../../../../shared/vendor-urdf/ur_description/urdf/ur5.urdf
    tool: ../../../data/tools/guide_tube.yaml
    role: guide
    base: {z: 0.75}
patient:
  X_WP: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 15]}
trajectories:
  - {name: T1, entry: [0.0252, 0.0177, 0.0846], target: [0.0162, 0.0090, 0.0629]}
  - {name: T2, entry: [0.0395, -0.0332, 0.0737], target: [0.0196, -0.0282, 0.0454]}
  - {name: T3, entry: [-0.0111, 0.0627, 0.0636], target: [0.0063, 0.0341, 0.0336]}
  - {name: T4, entry: [-0.0423, 0.0154, 0.0779], target: [-0.0328, 0.0110, 0.0498]}
  - {name: T5, entry: [-0.0345, -0.0597, 0.0579], target: [-0.0251, -0.0398, 0.0244]}
  - {name: T6, entry: [0.0116, 0.0202, 0.0869], target: [0.0189, 0.0151, 0.0175]}
  - {name: T7, entry: [0.0100, -0.0570, 0.0689], target: [0.0136, -0.0132, -0.0096]}
  - {name: T8, entry: [0.0693, 0.0252, 0.0516], target: [-0.0247, 0.0034, -0.0011]}
weights: {k1: 0.1, k2: 0.6, k3: 0.3}
bounds: {x: [-1.3, 1.3], y: [-1.3, 1.3]}
options: {roll: per-robot}
environment:
  - {name: head, sphere: {radius: 0.09}, pose: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 0]}}
  - {name: table, box: {size: [1.9, 0.55, 0.06]}, pose: {xyz: [1.06, 0.0, 0.97], rpy_deg: [0, 0, 0]}}
allowed_contacts:
  - [guide/tool, head]
  - [instrument/tool, head]
  - [assistant/tool, head]
  - [instrument/tool, guide/tool]
  - [assistant/tool, guide/tool]
  - [assistant/tool, instrument/tool]
