# The FASTKIT-like robot (fastkit_like.yaml) among a crate and a pillar; each base's chassis is its
# body (a prism up to 0.5 m, the posts' exit points just outside it); each winch holds between
# 0.3 m and 3.0 m of cable. Unlike fastkit_like.yaml, each cable goes to the platform corner on its
# own side in y: crossing cables at equal heights, as there, would meet (interference) everywhere. Made up to show the geometric conditions in 3-D (docs/conditions.md,
# docs/viewer.md).
#
# ASSUMED GEOMETRY, like fastkit_like.yaml (the paper gives no numbers); the scene is invented.
name: fastkit-warehouse
description: The FASTKIT-like robot among a crate and a pillar, with chassis bodies and cable length limits.
source: Assumed geometry (fastkit_like.yaml) and an invented scene.
gravity: 9.81
characteristic_length: 0.25   # m, about the platform's half-diagonal
end_effector: {kind: rigid_body, mass: 4.0}
obstacles:
  - {name: crate, box: {min: [-0.35, -0.3, 0.0], max: [0.35, 0.3, 0.35]}}
  - {name: pillar, cylinder: {center: [0.0, 0.95], radius: 0.12, height: 2.2}}
bases:
  - name: M1
    mass: 40.0
    center_of_mass: [-1.5, 0.0, 0.35]
    contacts: [[-1.9, -0.5, 0.0], [-1.1, -0.5, 0.0], [-1.1, 0.5, 0.0], [-1.9, 0.5, 0.0]]
    body: {footprint: [[-1.9, -0.5], [-1.2, -0.5], [-1.2, 0.5], [-1.9, 0.5]], height: 0.5}
    cables:
      - {name: C11, exit_point: [-1.15, -0.5, 1.8], attachment: [-0.2, -0.15, 0.1], tension: [5.0, 150.0], length: [0.3, 3.0]}
      - {name: C21, exit_point: [-1.15, 0.5, 1.8], attachment: [-0.2, 0.15, 0.1], tension: [5.0, 150.0], length: [0.3, 3.0]}
      - {name: C31, exit_point: [-1.15, -0.5, 0.25], attachment: [-0.2, -0.15, -0.1], tension: [5.0, 150.0], length: [0.3, 3.0]}
      - {name: C41, exit_point: [-1.15, 0.5, 0.25], attachment: [-0.2, 0.15, -0.1], tension: [5.0, 150.0], length: [0.3, 3.0]}
  - name: M2
    mass: 40.0
    center_of_mass: [1.5, 0.0, 0.35]
    contacts: [[1.1, -0.5, 0.0], [1.9, -0.5, 0.0], [1.9, 0.5, 0.0], [1.1, 0.5, 0.0]]
    body: {footprint: [[1.2, -0.5], [1.9, -0.5], [1.9, 0.5], [1.2, 0.5]], height: 0.5}
    cables:
      - {name: C12, exit_point: [1.15, -0.5, 1.8], attachment: [0.2, -0.15, 0.1], tension: [5.0, 150.0], length: [0.3, 3.0]}
      - {name: C22, exit_point: [1.15, 0.5, 1.8], attachment: [0.2, 0.15, 0.1], tension: [5.0, 150.0], length: [0.3, 3.0]}
      - {name: C32, exit_point: [1.15, -0.5, 0.25], attachment: [0.2, -0.15, -0.1], tension: [5.0, 150.0], length: [0.3, 3.0]}
      - {name: C42, exit_point: [1.15, 0.5, 0.25], attachment: [0.2, 0.15, -0.1], tension: [5.0, 150.0], length: [0.3, 3.0]}
