"""The book's figures: matplotlib in 2D, PyVista (off-screen) in 3D.

One module per part of the course, on one shared palette::

    common            palette, notebook set-up, 2D primitives, 3D helpers,
                      the interactive 3D view
    foundations       closest-point regions, Voronoi/Delaunay, tetrahedra (1-2)
    curves            curves, curve reconstructions, alpha complexes     (3-6)
    voronoi_surfaces  the cocone in the plane                            (7-9)
    scans             range images, scans, voxel states, cube cases    (10-14)
    implicit          slices of grid functions, ball pivoting's circle (15-19)

Every name is also here, so ``plotting.plot_points`` and
``from surfrec_edu.course.plotting import COLORS`` work whatever module holds
them. 2D helpers take ``ax=None`` and return the axes they drew on
(``ax.figure`` is the figure); 3D helpers take ``plotter=None`` and return
the ``pyvista.Plotter``. Plotting draws what the algorithms return: geometry
is computed in the algorithm modules, not here.
"""

from . import common, curves, foundations, implicit, scans, voronoi_surfaces
from .common import *  # noqa: F401,F403 (the names are listed in __all__)
from .curves import *  # noqa: F401,F403
from .foundations import *  # noqa: F401,F403
from .implicit import *  # noqa: F401,F403
from .scans import *  # noqa: F401,F403
from .voronoi_surfaces import *  # noqa: F401,F403

__all__ = [*common.__all__, *foundations.__all__, *curves.__all__,
           *voronoi_surfaces.__all__, *scans.__all__, *implicit.__all__]
