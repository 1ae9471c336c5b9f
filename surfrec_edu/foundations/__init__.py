"""Foundations (chapters 1-2): what every later part stands on.

``voronoi`` (Voronoi diagrams, Delaunay triangulations, circumspheres, the one
place that calls Qhull), ``mesh`` (topology, geometry and exact distances of
triangle meshes), ``io`` (point and mesh files) and ``normals`` (PCA normals
and their orientation).
"""
