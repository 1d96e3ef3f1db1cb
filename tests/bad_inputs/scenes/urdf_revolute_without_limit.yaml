# Bad input: the robot is ../urdf/revolute_without_limit.urdf.
name: bad-input base
robots:
  - name: guide
    urdf: ../urdf/revolute_without_limit.urdf
    tool: ../../../data/tools/guide_tube.yaml
    role: guide
    base: {z: 0.7, yaw_deg: 90}
    bounds: {x: [-0.9, 0.6], y: [-1.2, -0.45]}
patient:
  X_WP: {xyz: [0.0, 0.0, 1.10], rpy_deg: [0, 0, 15]}
trajectories:
  - {name: T1, entry: [0.0252, 0.0177, 0.0846], target: [0.0162, 0.0090, 0.0629]}
  - {name: T2, entry: [0.0395, -0.0332, 0.0737], target: [0.0196, -0.0282, 0.0454]}
weights: {k1: 0.1, k2: 0.6, k3: 0.3}
options: {starts: 1, max_evaluations: 200, seed: 1}
verification: {step: 0.005, robustness_samples: 4}
environment:
  - {name: head, sphere: {radius: 0.09}, pose: {xyz: [0.0, 0.0, 1.10]}}
allowed_contacts:
  - [guide/tool, head]
