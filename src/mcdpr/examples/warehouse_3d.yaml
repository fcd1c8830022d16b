# A spatial warehouse-like scene: the FASTKIT-like robot (fastkit_like.yaml) among a pallet and a
# pillar, with each base's chassis as its body and winches that hold 0.1 m to 3.2 m of cable.
#
# ASSUMED GEOMETRY, like fastkit_like.yaml, whose bases and tensions these are. Changed: every
# cable goes to the platform corner on its own side in y (no crossing cables, so cable against
# cable does not hide the other conditions), the chassis is a 0.2 m high prism under the exit
# points, and the platform has an inertia (a 4 kg, 0.4 m x 0.3 m x 0.2 m box) for dynamics.
name: warehouse-3d
description: The FASTKIT-like robot among a pallet and a pillar, with base bodies and cable length limits (assumed geometry).
source: Assumed geometry (fastkit_like.yaml) and an assumed scene.
gravity: 9.81
characteristic_length: 0.25   # m, about the platform's half-diagonal
end_effector: {kind: rigid_body, mass: 4.0, inertia: [0.0433, 0.0667, 0.0833]}   # kg m^2, a uniform box
obstacles:
  - {name: pallet, box: {min: [-0.6, 0.25, 0.0], max: [0.0, 0.9, 0.45]}}
  - {name: pillar, cylinder: {center: [0.75, -0.6], radius: 0.1, height: 2.5}}
bases:
  - name: M1
    mass: 40.0
    center_of_mass: [-1.5, 0.0, 0.35]
    contacts: [[-1.9, -0.5, 0.0], [-1.1, -0.5, 0.0], [-1.1, 0.5, 0.0], [-1.9, 0.5, 0.0]]
    body: {footprint: [[-1.9, -0.5], [-1.1, -0.5], [-1.1, 0.5], [-1.9, 0.5]], height: 0.2}
    cables:
      - {name: C11, exit_point: [-1.15, -0.5, 1.8], attachment: [-0.2, -0.15, 0.1], tension: [5.0, 150.0], length: [0.1, 3.2]}
      - {name: C21, exit_point: [-1.15, 0.5, 1.8], attachment: [-0.2, 0.15, 0.1], tension: [5.0, 150.0], length: [0.1, 3.2]}
      - {name: C31, exit_point: [-1.15, -0.5, 0.25], attachment: [-0.2, -0.15, -0.1], tension: [5.0, 150.0], length: [0.1, 3.2]}
      - {name: C41, exit_point: [-1.15, 0.5, 0.25], attachment: [-0.2, 0.15, -0.1], tension: [5.0, 150.0], length: [0.1, 3.2]}
  - name: M2
    mass: 40.0
    center_of_mass: [1.5, 0.0, 0.35]
    contacts: [[1.1, -0.5, 0.0], [1.9, -0.5, 0.0], [1.9, 0.5, 0.0], [1.1, 0.5, 0.0]]
    body: {footprint: [[1.1, -0.5], [1.9, -0.5], [1.9, 0.5], [1.1, 0.5]], height: 0.2}
    cables:
      - {name: C12, exit_point: [1.15, -0.5, 1.8], attachment: [0.2, -0.15, 0.1], tension: [5.0, 150.0], length: [0.1, 3.2]}
      - {name: C22, exit_point: [1.15, 0.5, 1.8], attachment: [0.2, 0.15, 0.1], tension: [5.0, 150.0], length: [0.1, 3.2]}
      - {name: C32, exit_point: [1.15, -0.5, 0.25], attachment: [0.2, -0.15, -0.1], tension: [5.0, 150.0], length: [0.1, 3.2]}
      - {name: C42, exit_point: [1.15, 0.5, 0.25], attachment: [0.2, 0.15, -0.1], tension: [5.0, 150.0], length: [0.1, 3.2]}
