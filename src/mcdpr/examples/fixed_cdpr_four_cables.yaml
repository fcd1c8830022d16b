# A classical planar CDPR: the geometry and cables of two_bases_four_cables.yaml with both frames
# bolted to the ground (fixed: true), so no base can tip and A_2 = A_1, a zonotope.
#
# ASSUMED GEOMETRY, as in two_bases_four_cables.yaml; the 0.5 kg end-effector is from the paper.
name: fixed-cdpr-four-cables
description: The four-cable geometry of the paper's Fig. 2 with fixed frames (a classical CDPR).
source: Assumed TurtleBot-like geometry; only the 0.5 kg end-effector is from the paper.
end_effector: {mass: 0.5}
bases:
  - name: F1
    mass: 4.0
    center_of_mass: [0.135, 0.25]
    contacts: [[0.0, 0.0], [0.25, 0.0]]
    fixed: true
    cables:
      - {name: C11, exit_point: [0.25, 1.0], tension: [0.5, 30.0]}
      - {name: C21, exit_point: [0.25, 0.3], tension: [0.5, 30.0]}
  - name: F2
    mass: 4.0
    center_of_mass: [1.865, 0.25]
    contacts: [[1.75, 0.0], [2.0, 0.0]]
    fixed: true
    cables:
      - {name: C12, exit_point: [1.75, 1.0], tension: [0.5, 30.0]}
      - {name: C22, exit_point: [1.75, 0.3], tension: [0.5, 30.0]}
