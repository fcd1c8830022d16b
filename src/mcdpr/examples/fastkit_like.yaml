# A FASTKIT-like mobile CDPR: two mobile bases, eight cables, a 6-DoF platform.
#
# ASSUMED GEOMETRY. FASTKIT (Rasheed et al., the paper's motivating prototype) has two mobile
# bases carrying four cables each to a 6-DoF platform, but no dimensions are published in the
# paper. Every number here is our assumption: each base is a 0.8 m x 1.0 m four-wheeled
# chassis of 40 kg (centre of gravity 0.35 m up, over its middle) with two posts at the
# corners of its inner side (y = -0.5 m and +0.5 m); each post has an upper exit point at 1.8 m
# and a lower one at 0.25 m. The bases stand 2.2 m apart (inner edges at x = -1.1 m and
# x = +1.1 m). The platform is a 0.4 m x 0.3 m x 0.2 m box of 4 kg; every cable crosses to the
# platform corner on the other side in y, which (of the layouts we tried) gives the largest
# wrench-feasible workspace at zero orientation.
name: fastkit-like
description: Two mobile bases, eight cables, a 6-DoF platform (FASTKIT-like, assumed geometry).
source: Assumed geometry; FASTKIT's layout (2 bases, 8 cables, 6-DoF platform) without its numbers.
gravity: 9.81
characteristic_length: 0.25   # m, about the platform's half-diagonal
end_effector: {kind: rigid_body, mass: 4.0}
bases:
  - name: M1
    mass: 40.0
    center_of_mass: [-1.5, 0.0, 0.35]
    contacts: [[-1.9, -0.5, 0.0], [-1.1, -0.5, 0.0], [-1.1, 0.5, 0.0], [-1.9, 0.5, 0.0]]
    cables:
      - {name: C11, exit_point: [-1.15, -0.5, 1.8], attachment: [-0.2, 0.15, 0.1], tension: [5.0, 150.0]}
      - {name: C21, exit_point: [-1.15, 0.5, 1.8], attachment: [-0.2, -0.15, 0.1], tension: [5.0, 150.0]}
      - {name: C31, exit_point: [-1.15, -0.5, 0.25], attachment: [-0.2, 0.15, -0.1], tension: [5.0, 150.0]}
      - {name: C41, exit_point: [-1.15, 0.5, 0.25], attachment: [-0.2, -0.15, -0.1], tension: [5.0, 150.0]}
  - name: M2
    mass: 40.0
    center_of_mass: [1.5, 0.0, 0.35]
    contacts: [[1.1, -0.5, 0.0], [1.9, -0.5, 0.0], [1.9, 0.5, 0.0], [1.1, 0.5, 0.0]]
    cables:
      - {name: C12, exit_point: [1.15, -0.5, 1.8], attachment: [0.2, 0.15, 0.1], tension: [5.0, 150.0]}
      - {name: C22, exit_point: [1.15, 0.5, 1.8], attachment: [0.2, -0.15, 0.1], tension: [5.0, 150.0]}
      - {name: C32, exit_point: [1.15, -0.5, 0.25], attachment: [0.2, 0.15, -0.1], tension: [5.0, 150.0]}
      - {name: C42, exit_point: [1.15, 0.5, 0.25], attachment: [0.2, -0.15, -0.1], tension: [5.0, 150.0]}
