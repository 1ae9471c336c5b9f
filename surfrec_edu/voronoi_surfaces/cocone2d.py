r"""The cocone in the plane: chapter 8's test where it can be drawn whole.

In the plane the cocone of a sample :math:`p` of a curve, with pole vector
:math:`v_p = p^+ - p`, is the part of its Voronoi cell within angle
:math:`\theta` of the line through :math:`p` perpendicular to :math:`v_p`
(the estimated tangent line), a double wedge instead of the surface's
double cone's complement. A Delaunay edge is kept when its dual Voronoi
edge meets the cocones of both of its samples: the same test as the
surface cocone's (:func:`surfrec_edu.voronoi_surfaces.cocone.segment_meets_cocone`),
one dimension down, with a Delaunay edge in place of a triangle. For a
dense enough sample of a smooth closed curve the kept edges are the
polygon that joins neighbouring samples along the curve.

Examples
--------
>>> t = np.linspace(0, 2 * np.pi, 40, endpoint=False)
>>> edges, _ = cocone_edges(np.c_[2 * np.cos(t), np.sin(t)], np.pi / 8)
>>> len(edges)      # the 40 edges of the polygon through the samples
40
"""

from typing import NamedTuple

import numpy as np

from .._validation import as_number, as_points
from ..curves.medial_axis import Poles, poles
from ..foundations import voronoi
from .cocone import segment_meets_cocone

__all__ = ["Cocone2D", "cocone_edges"]


class Cocone2D(NamedTuple):
    """The edges the 2D cocone keeps, and the poles it used.

    Attributes
    ----------
    edges : ndarray of int64, shape (k, 2)
        The Delaunay edges whose dual Voronoi edges meet the cocones of both
        of their samples, as index pairs into the points.
    poles : medial_axis.Poles
        The samples' poles; ``poles.normal_plus`` (n, 2) are the unit pole
        vectors the cocones are built around.
    """

    edges: np.ndarray
    poles: Poles


def _in_space(vectors):
    """Planar vectors (k, 2) as vectors of the plane z = 0 in space (k, 3)."""
    return np.c_[vectors, np.zeros(len(vectors))]


def cocone_edges(points, theta=np.pi / 8):
    """The Delaunay edges of a plane curve sample that meet both cocones.

    Parameters
    ----------
    points : array_like, shape (n, 2)
        Samples of a closed curve (at least three, not all on a line).
    theta : float, optional
        The cocone angle, in ``(0, pi/2)``; ``pi/8`` as in the paper.

    Returns
    -------
    Cocone2D
        ``edges`` (k, 2) and ``poles``; unpacks as ``edges, poles``.

    Raises
    ------
    TypeError
        If ``theta`` is not a real number.
    ValueError
        If ``points`` is not an (n, 2) array of finite numbers, or
        ``theta`` lies outside ``(0, pi/2)``.
    """
    points = as_points(points, dim=2)
    theta = as_number(theta, "theta", low=0.0, high=np.pi / 2,
                      low_open=True, high_open=True)
    tri = voronoi.delaunay(points)
    pole_data = poles(points, tri=tri)
    dual = voronoi.voronoi_edges_2d(tri)
    # a bounded dual edge runs from start to end, a ray from start outward
    step = np.where(dual.bounded[:, None], dual.end - dual.start,
                    dual.direction)
    keep = np.ones(len(dual.facets), dtype=bool)
    for end in range(2):                   # both samples of the edge
        site = dual.facets[:, end]
        keep &= segment_meets_cocone(
            _in_space(dual.start), _in_space(step), _in_space(points[site]),
            _in_space(pole_data.normal_plus[site]), theta, ray=~dual.bounded)
    return Cocone2D(dual.facets[keep].astype(np.int64), pole_data)
