"""One dictionary of the facts about a mesh, for the chapters and the CLI."""

import numpy as np

from ._core import collapsed, mesh_args, topology_faces
from .geometry import signed_volume, surface_area
from .topology import (boundary_edges, boundary_loops, connected_components,
                       edges, euler_characteristic, genus, is_closed,
                       is_edge_manifold, is_orientable, is_oriented,
                       is_vertex_manifold)

__all__ = ["summary"]


def summary(vertices, faces=None):
    """The facts about a mesh the chapters and the CLI report.

    Parameters
    ----------
    vertices : array_like, shape (n, 3), or Mesh
    faces : array_like, shape (m, 3), optional
        Omitted when ``vertices`` is a :class:`Mesh` or a pair.

    Returns
    -------
    dict
        ``n_vertices`` (all rows of ``vertices``), ``n_unreferenced_vertices``
        (by the faces topology counts), ``n_faces`` (all rows of ``faces``),
        ``n_collapsed_faces`` (rows repeating a vertex, which topology
        ignores), ``n_edges``, ``n_boundary_edges``, ``n_boundary_loops``,
        ``n_components`` (edge-connected), ``edge_manifold``,
        ``vertex_manifold``, ``closed``, ``oriented``, ``orientable``,
        ``euler_characteristic``, ``genus`` (None unless the mesh is a closed
        orientable surface), ``area``, ``volume`` (the signed volume, None
        unless closed and oriented).

    Examples
    --------
    >>> from surfrec_edu.foundations.mesh import torus_mesh
    >>> info = summary(torus_mesh())
    >>> info["closed"], info["euler_characteristic"], info["genus"]
    (True, 0, 1)
    """
    vertices, given = mesh_args(vertices, faces)
    faces = topology_faces(given)       # one warning for collapsed triangles
    labels = connected_components(faces)
    edge_manifold = is_edge_manifold(faces)
    vertex_manifold = is_vertex_manifold(faces)
    closed = is_closed(faces)
    oriented = is_oriented(faces)
    orientable = is_orientable(faces)
    surface = closed and edge_manifold and vertex_manifold and orientable
    return {
        "n_vertices": len(vertices),
        "n_unreferenced_vertices": len(vertices) - len(np.unique(faces)),
        "n_faces": len(given),
        "n_collapsed_faces": int(collapsed(given).sum()),
        "n_edges": len(edges(faces)),
        "n_boundary_edges": len(boundary_edges(faces)),
        "n_boundary_loops": len(boundary_loops(faces)),
        "n_components": int(labels.max()) + 1 if len(labels) else 0,
        "edge_manifold": edge_manifold,
        "vertex_manifold": vertex_manifold,
        "closed": closed,
        "oriented": oriented,
        "orientable": orientable,
        "euler_characteristic": euler_characteristic(faces),
        "genus": genus(faces) if surface else None,
        "area": surface_area(vertices, faces),
        "volume": signed_volume(vertices, faces) if closed and oriented else None,
    }
