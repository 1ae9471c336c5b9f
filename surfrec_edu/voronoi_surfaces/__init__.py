"""Surfaces from Voronoi diagrams (chapters 7-9).

``manifold`` (the extraction step crust and cocone share), ``crust3d``,
``cocone`` and ``powercrust``.
"""
