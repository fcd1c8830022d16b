"""Simulation: the MuJoCo check of the tipping prediction (`mujoco`, needs ``mcdpr[sim]``)."""
