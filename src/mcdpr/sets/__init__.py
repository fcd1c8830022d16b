"""Tension spaces and wrench sets: `tensions`, polygon and polytope geometry, the planar (`planar`) and
n-D (`general`) hull and hyperplane-shifting routes, and the `WrenchSet` values with their capacity
margin (`wrench_set`)."""
