"""Curves in the plane (chapters 3-6): the theory in its simplest setting.

``medial_axis`` (medial axes, and the poles that approximate them),
``sampling`` (local feature size and r-samples), ``crust2d`` (crust and
NN-crust) and ``alpha_shapes`` (alpha complexes, 2D and 3D).
"""
