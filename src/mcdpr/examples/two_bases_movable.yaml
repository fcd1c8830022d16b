# Two TurtleBot-like mobile bases with masts, four cables, a 0.5 kg point-mass end-effector:
# the planar MCDPR of Rasheed et al. (ICRA 2018), Figs. 2, 4-7.
#
# ASSUMED GEOMETRY. The paper gives no numbers but the 0.5 kg end-effector and "two TurtleBot
# bases". The bases follow a Kobuki (TurtleBot 2) seen from the side: rear caster at x = 0,
# drive-wheel axle 0.135 m ahead of it, front caster 0.25 m ahead (design notes, section 7); a
# base with its mast and winches is taken as 4 kg with its centre of gravity over the axle. The
# masts (1 m tall, exit points at 1.0 m and 0.3 m), the 2 m spacing and the tension limits are
# our choices, made so that all three workspace classes of Fig. 7b appear.
#
# PLACEMENT. The same robot with each base free to drive along the ground (mcdpr place, deploy,
# replan): M1 by -0.5 m to +0.6 m, M2 by -1.0 m to +0.5 m from the geometry below (the ranges
# are our choice too; with them the bases can stand side by side or 2.5 m apart).
name: two-turtlebots-four-cables-movable
description: Two TurtleBot-like bases facing each other, two cables each (Fig. 2 of the paper).
source: Assumed TurtleBot-like geometry; only the 0.5 kg end-effector is from the paper.
gravity: 9.81
end_effector: {mass: 0.5}
bases:
  - name: M1
    mass: 4.0
    center_of_mass: [0.135, 0.25]
    contacts: [[0.0, 0.0], [0.25, 0.0]]
    placement: {x: [-0.5, 0.6]}
    cables:
      - {name: C11, exit_point: [0.25, 1.0], tension: [0.5, 30.0]}
      - {name: C21, exit_point: [0.25, 0.3], tension: [0.5, 30.0]}
  - name: M2
    mass: 4.0
    center_of_mass: [1.865, 0.25]
    contacts: [[1.75, 0.0], [2.0, 0.0]]
    placement: {x: [-1.0, 0.5]}
    cables:
      - {name: C12, exit_point: [1.75, 1.0], tension: [0.5, 30.0]}
      - {name: C22, exit_point: [1.75, 0.3], tension: [0.5, 30.0]}
