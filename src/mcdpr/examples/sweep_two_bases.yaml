# A design sweep of the bundled two-base robot (mcdpr sweep; docs/sweeps.md): how heavy must base
# M1 be, and how strong cable C12, for the end-effector masses of a task? 9 x 5 x 4 = 180 designs.
robot: two_bases_four_cables.yaml
vary:                                   # a grid: [start, stop, count], or a list of values
  bases[0].mass: [2.0, 10.0, 9]
  bases[1].cables[0].tension[1]: [20.0, 60.0, 5]
  end_effector.mass: [0.5, 1.0, 1.5, 2.0]
# sample: {n: 10000, method: sobol, seed: 1}   # instead of the grid product
task: trajectory_inside.csv             # poses to hold: the path of Fig. 7b that stays feasible
workspace: {resolution: [200, 120]}     # the map of each design, on the unvaried robot's region
