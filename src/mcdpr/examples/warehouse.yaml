# The bundled two-base, four-cable robot (two_bases_four_cables.yaml) in a warehouse-like scene:
# a shelf, a pallet and a pillar between the bases; each base's body is its chassis and mast
# (the exit points sit on the mast's inner edge); each winch holds between 0.1 m and 1.9 m of cable.
#
# ASSUMED GEOMETRY, like two_bases_four_cables.yaml (the paper gives no numbers); the scene is
# made up to show every condition of docs/conditions.md.
name: warehouse-two-turtlebots
description: The bundled four-cable robot among a shelf, a pallet and a pillar (docs/conditions.md).
source: Assumed geometry (two_bases_four_cables.yaml) and an invented scene.
gravity: 9.81
end_effector: {mass: 0.5}
obstacles:
  - {name: shelf, polygon: [[0.60, 0.0], [0.80, 0.0], [0.80, 0.22], [0.60, 0.22]]}
  - {name: pallet, polygon: [[1.05, 0.0], [1.25, 0.0], [1.25, 0.08], [1.05, 0.08]]}
  - {name: pillar, polygon: [[1.38, 0.0], [1.43, 0.0], [1.43, 0.26], [1.38, 0.26]]}
bases:
  - name: M1
    mass: 4.0
    center_of_mass: [0.135, 0.25]
    contacts: [[0.0, 0.0], [0.25, 0.0]]
    body: [[0.0, 0.0], [0.25, 0.0], [0.25, 1.0], [0.22, 1.0], [0.22, 0.12], [0.0, 0.12]]
    cables:
      - {name: C11, exit_point: [0.25, 1.0], tension: [0.5, 30.0], length: [0.1, 1.9]}
      - {name: C21, exit_point: [0.25, 0.3], tension: [0.5, 30.0], length: [0.1, 1.9]}
  - name: M2
    mass: 4.0
    center_of_mass: [1.865, 0.25]
    contacts: [[1.75, 0.0], [2.0, 0.0]]
    body: [[1.75, 0.0], [2.0, 0.0], [2.0, 0.12], [1.78, 0.12], [1.78, 1.0], [1.75, 1.0]]
    cables:
      - {name: C12, exit_point: [1.75, 1.0], tension: [0.5, 30.0], length: [0.1, 1.9]}
      - {name: C22, exit_point: [1.75, 0.3], tension: [0.5, 30.0], length: [0.1, 1.9]}
