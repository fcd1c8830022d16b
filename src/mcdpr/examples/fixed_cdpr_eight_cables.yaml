# A classical spatial CDPR: a fixed 4 m x 3 m x 2.5 m frame, eight cables, a 6-DoF platform.
#
# ASSUMED GEOMETRY, in the usual "suspended + lower cables" layout of 8-cable CDPRs (as in
# IPAnema- or CoGiRo-like frames): four cables leave the top corners of the frame and four the
# bottom corners; each goes to a corner of a 0.4 m x 0.3 m x 0.2 m platform, crossed in pairs so
# that the platform can resist moments. No published robot's numbers are used. The frame is one
# base bolted to the ground (fixed: true), so A_2 = A_1 is the zonotope W([t_min, t_max]^8).
name: fixed-cdpr-eight-cables
description: Classical fixed-frame spatial CDPR with eight cables and a 6-DoF platform.
source: Assumed geometry (a generic 8-cable frame); not from a published robot.
gravity: 9.81
characteristic_length: 0.25   # m, about the platform's half-diagonal
end_effector: {kind: rigid_body, mass: 5.0}
bases:
  - name: frame
    fixed: true
    mass: 200.0
    center_of_mass: [0.0, 0.0, 1.25]
    contacts: [[-2.0, -1.5, 0.0], [2.0, -1.5, 0.0], [2.0, 1.5, 0.0], [-2.0, 1.5, 0.0]]
    cables:
      - {name: T1, exit_point: [-2.0, -1.5, 2.5], attachment: [-0.2, 0.15, 0.1], tension: [5.0, 300.0]}
      - {name: T2, exit_point: [2.0, -1.5, 2.5], attachment: [0.2, 0.15, 0.1], tension: [5.0, 300.0]}
      - {name: T3, exit_point: [2.0, 1.5, 2.5], attachment: [0.2, -0.15, 0.1], tension: [5.0, 300.0]}
      - {name: T4, exit_point: [-2.0, 1.5, 2.5], attachment: [-0.2, -0.15, 0.1], tension: [5.0, 300.0]}
      - {name: B1, exit_point: [-2.0, -1.5, 0.0], attachment: [-0.2, -0.15, -0.1], tension: [5.0, 300.0]}
      - {name: B2, exit_point: [2.0, -1.5, 0.0], attachment: [0.2, -0.15, -0.1], tension: [5.0, 300.0]}
      - {name: B3, exit_point: [2.0, 1.5, 0.0], attachment: [0.2, 0.15, -0.1], tension: [5.0, 300.0]}
      - {name: B4, exit_point: [-2.0, 1.5, 0.0], attachment: [-0.2, 0.15, -0.1], tension: [5.0, 300.0]}
