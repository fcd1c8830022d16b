# Two TurtleBot-like mobile bases, three cables: base M1 carries two, base M2 one (Fig. 3 of
# Rasheed et al., ICRA 2018). With one cable, M2's tipping constraint only lowers that cable's
# maximum tension; with two, M1's tension space loses a corner.
#
# ASSUMED GEOMETRY: the same TurtleBot-like bases and masts as two_bases_four_cables.yaml
# (Kobuki side view, 4 kg with mast, centre of gravity over the drive axle); only the 0.5 kg
# end-effector is from the paper.
name: two-turtlebots-three-cables
description: Two TurtleBot-like bases; M1 with two cables, M2 with one (Fig. 3 of the paper).
source: Assumed TurtleBot-like geometry; only the 0.5 kg end-effector is from the paper.
end_effector: {mass: 0.5}
bases:
  - name: M1
    mass: 4.0
    center_of_mass: [0.135, 0.25]
    contacts: [[0.0, 0.0], [0.25, 0.0]]
    cables:
      - {name: C11, exit_point: [0.25, 1.0], tension: [0.5, 30.0]}
      - {name: C21, exit_point: [0.25, 0.3], tension: [0.5, 30.0]}
  - name: M2
    mass: 4.0
    center_of_mass: [1.865, 0.25]
    contacts: [[1.75, 0.0], [2.0, 0.0]]
    cables:
      - {name: C22, exit_point: [1.75, 1.0], tension: [0.5, 30.0]}
