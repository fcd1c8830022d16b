# A spatial MCDPR on four mobile bases with wheel slip: eight cables, a 6-DoF platform.
#
# ASSUMED GEOMETRY. Published four-base systems (four differential-drive robots, eight cables,
# tension, tipping and wheel-slip conditions) give no numbers we can use, so all of these are
# our choices: four 25 kg bases of 0.6 m x 0.6 m at the corners of a 3 m x 3 m square, each with
# a mast carrying an upper exit point (2.0 m) and a lower one (0.3 m); the cables go to the
# corners of a 0.3 m x 0.3 m x 0.2 m platform of 2 kg, in a crossed 8-cable layout: each base's
# upper cable goes to the upper corner a quarter turn anticlockwise from it, its lower cable to
# the lower corner a quarter turn clockwise (uncrossed cables cannot resist a yaw moment).
# Friction: 0.2 for each base as a whole (wheels that roll or castor sideways resist little),
# modelled by an inscribed 8-face pyramid. With these numbers all four classes appear.
name: four-bases-eight-cables
description: Four mobile bases with friction, eight cables, a 6-DoF platform (assumed geometry).
source: Assumed geometry; inspired by four-base, eight-cable MCDPRs in the literature, not their numbers.
gravity: 9.81
characteristic_length: 0.2
end_effector: {kind: rigid_body, mass: 2.0}
bases:
  - name: M1
    mass: 25.0
    friction: 0.2
    center_of_mass: [-1.5, -1.5, 0.3]
    contacts: [[-1.8, -1.8, 0.0], [-1.2, -1.8, 0.0], [-1.2, -1.2, 0.0], [-1.8, -1.2, 0.0]]
    cables:
      - {name: U1, exit_point: [-1.35, -1.35, 2.0], attachment: [0.15, -0.15, 0.1], tension: [2.0, 80.0]}
      - {name: L1, exit_point: [-1.35, -1.35, 0.3], attachment: [-0.15, 0.15, -0.1], tension: [2.0, 80.0]}
  - name: M2
    mass: 25.0
    friction: 0.2
    center_of_mass: [1.5, -1.5, 0.3]
    contacts: [[1.2, -1.8, 0.0], [1.8, -1.8, 0.0], [1.8, -1.2, 0.0], [1.2, -1.2, 0.0]]
    cables:
      - {name: U2, exit_point: [1.35, -1.35, 2.0], attachment: [0.15, 0.15, 0.1], tension: [2.0, 80.0]}
      - {name: L2, exit_point: [1.35, -1.35, 0.3], attachment: [-0.15, -0.15, -0.1], tension: [2.0, 80.0]}
  - name: M3
    mass: 25.0
    friction: 0.2
    center_of_mass: [1.5, 1.5, 0.3]
    contacts: [[1.2, 1.2, 0.0], [1.8, 1.2, 0.0], [1.8, 1.8, 0.0], [1.2, 1.8, 0.0]]
    cables:
      - {name: U3, exit_point: [1.35, 1.35, 2.0], attachment: [-0.15, 0.15, 0.1], tension: [2.0, 80.0]}
      - {name: L3, exit_point: [1.35, 1.35, 0.3], attachment: [0.15, -0.15, -0.1], tension: [2.0, 80.0]}
  - name: M4
    mass: 25.0
    friction: 0.2
    center_of_mass: [-1.5, 1.5, 0.3]
    contacts: [[-1.8, 1.2, 0.0], [-1.2, 1.2, 0.0], [-1.2, 1.8, 0.0], [-1.8, 1.8, 0.0]]
    cables:
      - {name: U4, exit_point: [-1.35, 1.35, 2.0], attachment: [-0.15, -0.15, 0.1], tension: [2.0, 80.0]}
      - {name: L4, exit_point: [-1.35, 1.35, 0.3], attachment: [0.15, 0.15, -0.1], tension: [2.0, 80.0]}
