"""Statics at a pose: pose conventions and the wrench matrix (`platform`, `planar`), and every base
constraint as linear rows in the base's cable wrench (`constraints`)."""
