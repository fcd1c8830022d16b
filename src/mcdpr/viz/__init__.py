"""Plots (`plots`) and the paper's kinds of figures (`figures`); matplotlib is imported lazily."""
