"""Range images: the grids of points a scanner measures, and the Stanford reader.

A range image is what one sweep of a scanner gives: a grid of ``H`` rows and
``W`` columns, each cell either a 3D point (the surface point seen along
that cell's line of sight) or nothing (NaN) where the scanner saw no
surface. The grid is the image's great asset: neighbouring cells are
neighbouring samples, so a range image triangulates itself (chapter 10),
and the direction each point was seen from is known, which orients normals
and tells free space from occupied space (chapter 13).

:class:`RangeImage` holds the grid in the scan's own frame together with
its pose, the rigid motion taking the scan frame to the world frame, and
the viewing geometry. :func:`read_stanford_range_grid` reads the range
scans of the Stanford 3D Scanning Repository [1]_ and
:func:`read_stanford_conf` their registration file.

References
----------
.. [1] The Stanford 3D Scanning Repository, Stanford Computer Graphics
   Laboratory, http://graphics.stanford.edu/data/3Dscanrep/
.. [2] G. Turk and M. Levoy, "Zippered polygon meshes from range images",
   SIGGRAPH 1994.
"""

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from scipy.ndimage import distance_transform_edt

from .._validation import as_faces, as_number
from ..foundations import mesh
from ..foundations.io import ply_vertex_arrays, read_ply_elements
from ..foundations.mesh import vertex_normals
from ._frames import check_pose, check_vector, real_array

__all__ = [
    "RangeImage",
    "read_stanford_range_grid",
    "read_stanford_conf",
    "quaternion_to_matrix",
    "rigid_pose",
    "valid_pixel_index",
    "pixel_vertex_index",
    "grid_spacing",
    "triangulate",
    "pixel_normals",
    "confidence",
    "grid_triangles",
    "EDGE_FACTOR",
]

@dataclass(eq=False)
class RangeImage:
    """A grid of scanned points with its pose and viewing geometry.

    Parameters
    ----------
    points : array_like, shape (H, W, 3)
        The point of each grid cell in the scan's own frame; all three
        coordinates NaN where the scanner saw nothing.
    pose : array_like, shape (4, 4), optional
        The rigid motion from the scan frame to the world frame, acting on
        column vectors: ``world = pose[:3, :3] @ p + pose[:3, 3]``. The
        identity by default.
    view_direction : array_like, shape (3,), optional
        In the scan frame, the unit direction in which the lines of sight
        travel, from the scanner to the surface (normalised on input). For
        the Stanford scans, and by default, ``(0, 0, -1)``: the scanner sits
        on the +z side and looks toward -z. For a perspective scanner, the
        direction of the optical axis.
    sensor_origin : array_like, shape (3,), optional
        In the scan frame, the centre of projection of a perspective scanner,
        from which every line of sight starts. None (the default) for an
        orthographic scanner, whose lines of sight are all parallel to
        ``view_direction``.
    name : str, optional
        A label, for example the scan's file name without suffix.

    Attributes
    ----------
    valid : ndarray of bool, shape (H, W)
        Cells holding a point.
    shape : tuple of int
        ``(H, W)``.

    Raises
    ------
    ValueError
        If ``points`` is not ``(H, W, 3)``, a cell is partly NaN or infinite,
        no cell holds a point, ``pose`` is not a rigid motion (finite,
        orthonormal 3x3 block with determinant +1, last row ``0 0 0 1``),
        ``view_direction`` is zero, or a vector has the wrong shape.

    Examples
    --------
    >>> grid = np.full((2, 3, 3), np.nan)
    >>> grid[0, 0] = (0.0, 0.0, 1.0)
    >>> grid[1, 2] = (1.0, 0.5, 0.9)
    >>> image = RangeImage(grid, name="tiny")
    >>> image.shape, int(image.valid.sum())
    ((2, 3), 2)
    >>> image.world_points().shape
    (2, 3)
    """

    points: np.ndarray
    pose: np.ndarray = field(default_factory=lambda: np.eye(4))
    view_direction: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, -1.0]))
    sensor_origin: np.ndarray | None = None
    name: str = ""

    def __post_init__(self):
        points = np.asarray(self.points)
        if points.dtype == object or not (
            np.issubdtype(points.dtype, np.floating) or np.issubdtype(points.dtype, np.integer)
        ):
            raise TypeError(f"points must hold real numbers, got dtype {points.dtype}")
        points = np.array(points, dtype=np.float64)
        if points.ndim != 3 or points.shape[2] != 3 or points.shape[0] == 0 or points.shape[1] == 0:
            raise ValueError(f"points must have shape (H, W, 3) with H, W >= 1, got {points.shape}")
        finite = np.isfinite(points)
        nan = np.isnan(points)
        if np.any(~finite & ~nan):
            raise ValueError("points contains infinite coordinates; use NaN for cells without a sample")
        partial = finite.any(axis=2) & ~finite.all(axis=2)
        if partial.any():
            row, col = np.argwhere(partial)[0]
            raise ValueError(
                f"points has cells with some but not all coordinates NaN (first: row {row}, "
                f"column {col}); a cell is either a point or all NaN"
            )
        if not finite.any():
            raise ValueError("the range image has no valid pixels (every cell is NaN)")
        self.points = points
        self.pose = check_pose(self.pose)
        direction = check_vector(self.view_direction, "view_direction")
        length = np.linalg.norm(direction)
        if length == 0:
            raise ValueError("view_direction must not be the zero vector")
        self.view_direction = direction / length
        if self.sensor_origin is not None:
            self.sensor_origin = check_vector(self.sensor_origin, "sensor_origin")
            at_origin = np.all(points == self.sensor_origin, axis=2)
            if at_origin.any():
                row, col = np.argwhere(at_origin)[0]
                raise ValueError(
                    f"the point of cell (row {row}, column {col}) is the sensor_origin: "
                    "a line of sight needs a point away from the centre of projection"
                )
        self.name = str(self.name)

    @property
    def shape(self):
        """``(H, W)``, the grid's rows and columns."""
        return self.points.shape[:2]

    @property
    def valid(self):
        """ndarray of bool, shape (H, W): True where a cell holds a point."""
        return np.isfinite(self.points[..., 0])

    def valid_points(self):
        """The points of the valid cells, row by row, in the scan frame.

        Returns
        -------
        points : ndarray of float64, shape (k, 3)
            ``k = valid.sum()``, in row-major order of the grid.
        """
        return self.points[self.valid]

    def world_points(self):
        """The points of the valid cells, row by row, in the world frame.

        Returns
        -------
        points : ndarray of float64, shape (k, 3)
            ``pose`` applied to :meth:`valid_points`.
        """
        rotation, translation = self.pose[:3, :3], self.pose[:3, 3]
        return self.valid_points() @ rotation.T + translation

    def lines_of_sight(self):
        """Unit directions from the scanner to each valid point, in the scan frame.

        Returns
        -------
        directions : ndarray of float64, shape (k, 3)
            ``view_direction`` repeated for an orthographic scanner; the unit
            vectors from ``sensor_origin`` to the points for a perspective one.
        """
        points = self.valid_points()
        if self.sensor_origin is None:
            return np.broadcast_to(self.view_direction, points.shape).copy()
        rays = points - self.sensor_origin
        return rays / np.linalg.norm(rays, axis=1, keepdims=True)

    def to_world(self):
        """The same scan expressed in the world frame.

        Returns
        -------
        RangeImage
            Points moved by ``pose`` (NaN cells stay NaN), ``pose`` the
            identity, ``view_direction`` rotated and ``sensor_origin`` moved
            accordingly, the same name.
        """
        rotation, translation = self.pose[:3, :3], self.pose[:3, 3]
        points = self.points @ rotation.T + translation  # NaN stays NaN
        origin = None if self.sensor_origin is None else rotation @ self.sensor_origin + translation
        return RangeImage(points, np.eye(4), rotation @ self.view_direction, origin, self.name)


def quaternion_to_matrix(q):
    """The rotation matrix of a quaternion given scalar last, ``(x, y, z, w)``.

    The quaternion is normalised first, so that a stored quaternion a little
    off unit length (``bun.conf``'s are off by up to 4e-7) still gives an
    orthonormal matrix.

    Parameters
    ----------
    q : array_like, shape (4,) or (n, 4)
        ``(qx, qy, qz, qw)``: vector part first, scalar part last.

    Returns
    -------
    R : ndarray of float64, shape (3, 3) or (n, 3, 3)
        The matrix of the rotation ``v -> q v q*`` (Hamilton convention):
        ``R @ v`` rotates ``v`` by the angle ``2 arccos(w)`` about the axis
        ``(x, y, z)``.

    Raises
    ------
    ValueError
        If the shape is wrong, a value is not finite, or the quaternion is
        zero.

    Examples
    --------
    >>> s = np.sqrt(0.5)
    >>> R = quaternion_to_matrix([0, 0, s, s])  # 90 degrees about z
    >>> bool(np.allclose(R @ [1, 0, 0], [0, 1, 0]))
    True
    """
    q = np.array(q, dtype=np.float64)
    if q.ndim not in (1, 2) or q.shape[-1] != 4:
        raise ValueError(f"q must have shape (4,) or (n, 4), got {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError("q contains NaN or infinite values")
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm == 0):
        raise ValueError("q must not be the zero quaternion")
    x, y, z, w = np.moveaxis(q / norm, -1, 0)
    R = np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
            np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
            np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )
    return R


def rigid_pose(rotation, translation):
    """The 4x4 matrix of ``p -> rotation @ p + translation``.

    Parameters
    ----------
    rotation : array_like, shape (3, 3)
    translation : array_like, shape (3,)

    Returns
    -------
    pose : ndarray of float64, shape (4, 4)

    Raises
    ------
    TypeError
        If the values are not real numbers.
    ValueError
        If the shapes are wrong or the result is not a rigid motion.
    """
    rotation = real_array(rotation, "rotation")
    translation = real_array(translation, "translation")
    if rotation.shape != (3, 3):
        raise ValueError(f"rotation must have shape (3, 3), got {rotation.shape}")
    if translation.shape != (3,):
        raise ValueError(f"translation must have shape (3,), got {translation.shape}")
    pose = np.eye(4)
    pose[:3, :3] = rotation
    pose[:3, 3] = translation
    return check_pose(pose)


def _obj_info_int(header, key, path):
    for line in header.obj_info:
        parts = line.split()
        if len(parts) == 2 and parts[0] == key:
            try:
                return int(parts[1])
            except ValueError:
                break
    raise ValueError(f"{path}: no 'obj_info {key} <integer>' line in the PLY header")


def read_stanford_range_grid(path, *, pose=None):
    """Read a range scan of the Stanford 3D Scanning Repository.

    The file is a PLY file whose header has ``obj_info num_cols W`` and
    ``obj_info num_rows H`` lines, with a ``vertex`` element (x, y, z) and a
    ``range_grid`` element of ``H * W`` entries in row-major order, each a
    list of 0 or 1 vertex indices: the vertex seen at that grid cell, if any.

    In the scan frame of these Cyberware scans, ``x = 0.0005 * column -
    0.1275`` (plus 0.00025 on odd rows, which are interlaced), ``y`` depends
    on the row (and slightly on ``z``: the lines of sight fan by about 6
    degrees in the y-z plane), and the scanner looks toward -z, so the
    range image gets ``view_direction = (0, 0, -1)`` and no sensor origin
    (an orthographic approximation).

    Parameters
    ----------
    path : str or os.PathLike
        For example ``stanford_bunny/data/bun000.ply``.
    pose : array_like, shape (4, 4), optional
        The scan's pose, for example from :func:`read_stanford_conf`; the
        identity by default.

    Returns
    -------
    RangeImage
        ``points`` of shape ``(H, W, 3)`` (NaN where the grid is empty), in
        the scan frame; ``name`` the file name without its suffix.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If the file is not a PLY file, lacks the ``num_cols``/``num_rows``
        lines, the vertex element or the ``range_grid`` element, the grid has
        the wrong number of cells, a cell lists more than one vertex, or an
        index is out of range.

    Examples
    --------
    >>> import os
    >>> scan = read_stanford_range_grid(
    ...     os.path.join(os.environ["SURFREC_DATA"], "stanford_bunny/data/bun000.ply")
    ... )  # doctest: +SKIP
    >>> scan.shape, int(scan.valid.sum())  # doctest: +SKIP
    ((400, 512), 40256)
    """

    path = Path(path)
    header, elements = read_ply_elements(path)
    cols = _obj_info_int(header, "num_cols", path)
    rows = _obj_info_int(header, "num_rows", path)
    vertices = ply_vertex_arrays(path, elements)
    grid = elements.get("range_grid")
    if grid is None:
        raise ValueError(f"{path}: the PLY file has no 'range_grid' element; is it a Stanford range scan?")
    lists = next((column for column in grid.values() if hasattr(column, "lengths")), None)
    if lists is None:
        raise ValueError(f"{path}: the 'range_grid' element has no list property of vertex indices")
    if len(lists) != rows * cols:
        raise ValueError(
            f"{path}: the range grid has {len(lists)} cells, but num_rows x num_cols = "
            f"{rows} x {cols} = {rows * cols}"
        )
    if len(lists) and lists.lengths.max() > 1:
        raise ValueError(f"{path}: a range grid cell lists more than one vertex")
    indices = lists.values.astype(np.int64)
    if indices.size and (indices.min() < 0 or indices.max() >= len(vertices)):
        raise ValueError(f"{path}: a range grid cell refers to a vertex that does not exist")
    points = np.full((rows * cols, 3), np.nan)
    points[lists.lengths == 1] = vertices[indices]
    return RangeImage(
        points.reshape(rows, cols, 3),
        pose=np.eye(4) if pose is None else pose,
        view_direction=(0.0, 0.0, -1.0),
        name=path.stem,
    )


def read_stanford_conf(path):
    """Read the poses of a Stanford ``.conf`` registration file.

    Each ``bmesh <file> tx ty tz qx qy qz qw`` line gives a scan's
    translation ``t`` and rotation quaternion ``q`` (scalar last). With
    ``R = quaternion_to_matrix(q)`` (``q`` normalised), a point ``p`` of the
    scan lies at ``R.T @ p + t`` in the world frame (the frame of the
    zippered ``bun_zipper.ply``): the pose's rotation block is ``R.T``.
    ``camera`` lines and blank lines are ignored.

    Parameters
    ----------
    path : str or os.PathLike
        For example ``stanford_bunny/data/bun.conf``.

    Returns
    -------
    poses : dict of str to ndarray of float64, shape (4, 4)
        Scan name (the file name of the ``bmesh`` line without a ``.ply``
        suffix, e.g. ``"bun045"``) to its scan-to-world pose, in the order
        of the file.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If a ``bmesh`` line does not have a file name and seven numbers, a
        quaternion is zero, a scan is listed twice, or there are no
        ``bmesh`` lines.

    Examples
    --------
    >>> import os
    >>> poses = read_stanford_conf(
    ...     os.path.join(os.environ["SURFREC_DATA"], "stanford_bunny/data/bun.conf")
    ... )  # doctest: +SKIP
    >>> list(poses)[:3]  # doctest: +SKIP
    ['bun000', 'bun045', 'bun090']
    """
    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    poses = {}
    for number, line in enumerate(path.read_text(errors="replace").splitlines(), start=1):
        parts = line.split()
        if not parts or parts[0] != "bmesh":
            continue
        if len(parts) != 9:
            raise ValueError(
                f"{path}: line {number}: expected 'bmesh <file> tx ty tz qx qy qz qw', got {line.strip()!r}"
            )
        try:
            values = np.array(parts[2:], dtype=np.float64)
        except ValueError:
            raise ValueError(f"{path}: line {number}: the translation and quaternion must be numbers") from None
        try:
            rotation = quaternion_to_matrix(values[3:])
        except ValueError as error:
            raise ValueError(f"{path}: line {number}: {error}") from None
        name = parts[1][:-4] if parts[1].lower().endswith(".ply") else parts[1]
        if name in poses:
            raise ValueError(f"{path}: line {number}: scan {name!r} is listed twice")
        poses[name] = rigid_pose(rotation.T, values[:3])
    if not poses:
        raise ValueError(f"{path}: no 'bmesh' lines: not a Stanford .conf file")
    return poses


# ---------------------------------------------------------------------------
# triangulation and confidence (chapter 10)

#: Default ``max_edge`` of :func:`triangulate`, in multiples of the image's
#: median grid spacing: wide enough for the diagonals of a sheared grid and
#: the gentle slopes of a surface, narrow enough to cut across a step.
EDGE_FACTOR = 4.0


def valid_pixel_index(range_image):
    """The grid cell ``(row, column)`` of each valid point, in row-major order.

    Vertex ``i`` of :func:`triangulate` (and row ``i`` of
    :meth:`RangeImage.valid_points`) is the point of cell
    ``valid_pixel_index(image)[i]``; the inverse map is
    :func:`pixel_vertex_index`.

    Parameters
    ----------
    range_image : RangeImage

    Returns
    -------
    pixels : ndarray of int64, shape (n, 2)
        ``n = valid.sum()``; column 0 the row, column 1 the column.

    Examples
    --------
    >>> grid = np.full((2, 3, 3), np.nan)
    >>> grid[0, 2] = grid[1, 0] = (0.0, 0.0, 1.0)
    >>> valid_pixel_index(RangeImage(grid)).tolist()
    [[0, 2], [1, 0]]
    """
    _check_range_image(range_image)
    return np.argwhere(range_image.valid).astype(np.int64)


def pixel_vertex_index(range_image):
    """The vertex index of each grid cell: the inverse of :func:`valid_pixel_index`.

    Parameters
    ----------
    range_image : RangeImage

    Returns
    -------
    index : ndarray of int64, shape (H, W)
        ``index[r, c]`` is the row of :meth:`RangeImage.valid_points` (and
        the vertex of :func:`triangulate`) holding cell ``(r, c)``'s point;
        -1 where the cell is empty.

    Examples
    --------
    >>> grid = np.full((2, 3, 3), np.nan)
    >>> grid[0, 2] = grid[1, 0] = (0.0, 0.0, 1.0)
    >>> pixel_vertex_index(RangeImage(grid)).tolist()
    [[-1, -1, 0], [1, -1, -1]]
    """
    _check_range_image(range_image)
    valid = range_image.valid
    index = np.full(valid.shape, -1, dtype=np.int64)
    index[valid] = np.arange(int(valid.sum()))
    return index


def _check_range_image(range_image, name="range_image"):
    if not isinstance(range_image, RangeImage):
        raise TypeError(f"{name} must be a RangeImage, got {type(range_image).__name__}")
    return range_image


def grid_spacing(range_image):
    """The median distance between horizontally or vertically adjacent valid points.

    Parameters
    ----------
    range_image : RangeImage

    Returns
    -------
    spacing : float
        In the units of the points; for the Stanford scans about 0.6 mm.

    Raises
    ------
    ValueError
        If no two adjacent cells are both valid.
    """
    p = _check_range_image(range_image).points
    lengths = np.concatenate([
        np.linalg.norm(p[:, 1:] - p[:, :-1], axis=2).ravel(),
        np.linalg.norm(p[1:] - p[:-1], axis=2).ravel(),
    ])
    lengths = lengths[np.isfinite(lengths)]
    if lengths.size == 0:
        raise ValueError("the range image has no two adjacent valid cells: no grid spacing")
    return float(np.median(lengths))


def _sight_lines(range_image, points):
    """Unit lines of sight (scanner to surface) at the given scan-frame points."""
    if range_image.sensor_origin is None:
        return np.broadcast_to(range_image.view_direction, points.shape)
    rays = points - range_image.sensor_origin
    length = np.linalg.norm(rays, axis=-1, keepdims=True)
    return np.divide(rays, length, out=np.zeros_like(rays), where=length > 0)


def _check_angle(angle, name):
    if angle is None:
        return None
    angle = float(angle)
    if not 0 < angle <= np.pi / 2:
        raise ValueError(f"{name} must lie in (0, pi/2] radians, got {angle}")
    return angle


def triangulate(range_image, *, max_edge=None, max_angle=np.deg2rad(75),
                return_rejected=False):
    """Triangulate a range image along its grid, dropping depth discontinuities.

    Every grid square (cells ``(r, c)``, ``(r, c+1)``, ``(r+1, c)``,
    ``(r+1, c+1)``) whose four corners are valid is split into two
    triangles along its shorter diagonal; a square with exactly three valid
    corners gives the one triangle of those three. A triangle is then
    dropped when it probably spans a depth discontinuity rather than a
    piece of surface (Turk and Levoy 1994 [2]_): when one of its edges is
    longer than ``max_edge``, or when its normal makes an angle of more
    than ``max_angle`` with the line of sight (a surface seen that
    obliquely is mostly the wall between a near and a far surface).

    Parameters
    ----------
    range_image : RangeImage
    max_edge : float, optional
        The longest edge kept, in the units of the points. Default
        ``EDGE_FACTOR`` (4) times :func:`grid_spacing`. ``np.inf`` keeps
        every length.
    max_angle : float or None, optional
        The largest angle, in radians, between a kept triangle's normal and
        the reversed line of sight; default 75 degrees. None keeps every
        orientation.
    return_rejected : bool, optional
        Also return the triangles that were dropped (oriented the same way),
        to draw what the discontinuity test removed.

    Returns
    -------
    vertices : ndarray of float64, shape (n, 3)
        The valid points in row-major order of their cells, in the frame the
        range image stores them in (the scan frame; the world frame for
        ``load_bunny_scans(aligned=True)``). Vertex ``i`` is cell
        ``valid_pixel_index(range_image)[i]``.
    faces : ndarray of int64, shape (m, 3)
        Oriented to face the scanner: each normal ``(b - a) x (c - a)``
        points against the line of sight (``n . view_direction < 0``).
    rejected : ndarray of int64, shape (k, 3)
        Only with ``return_rejected``.

    Raises
    ------
    TypeError
        If ``range_image`` is not a :class:`RangeImage`.
    ValueError
        If ``max_edge`` is not positive or ``max_angle`` is not in
        ``(0, pi/2]``.

    Examples
    --------
    >>> x, y = np.meshgrid(np.arange(3.0), np.arange(2.0))
    >>> image = RangeImage(np.dstack([x, y, np.zeros_like(x)]))
    >>> vertices, faces = triangulate(image)
    >>> vertices.shape, faces.shape
    ((6, 3), (4, 3))
    """
    _check_range_image(range_image)
    max_angle = _check_angle(max_angle, "max_angle")
    if max_edge is None:
        try:
            max_edge = EDGE_FACTOR * grid_spacing(range_image)
        except ValueError:  # no two adjacent valid cells: no triangles
            max_edge = np.inf
        if max_edge == 0:
            raise ValueError(
                "most adjacent valid cells hold the same point (grid "
                "spacing 0), so the default max_edge (EDGE_FACTOR times "
                "the spacing) is 0; give max_edge")
    max_edge = float(max_edge)     # inf allowed: no edge test
    if not max_edge > 0:
        raise ValueError(f"max_edge must be positive, got {max_edge}")
    vertices = range_image.valid_points()
    faces = grid_triangles(pixel_vertex_index(range_image), vertices)

    # orient each triangle toward the scanner: n . (line of sight) < 0
    p0, p1, p2 = (vertices[faces[:, j]] for j in range(3))
    normals = np.cross(p1 - p0, p2 - p0)
    sight = _sight_lines(range_image, (p0 + p1 + p2) / 3.0)
    facing = np.einsum("ij,ij->i", normals, sight)
    flip = facing > 0
    faces[flip] = faces[flip][:, [0, 2, 1]]

    # the discontinuity test: long edges, or seen too obliquely
    edges = np.stack([p1 - p0, p2 - p1, p0 - p2])              # (3, m, 3)
    longest = np.sqrt(np.einsum("eij,eij->ei", edges, edges).max(axis=0))
    area2 = np.linalg.norm(normals, axis=1)                    # 2 x area
    keep = (longest <= max_edge) & (area2 > 0)
    if max_angle is not None:
        with np.errstate(invalid="ignore", divide="ignore"):
            cosine = np.abs(facing) / area2
        keep &= cosine >= np.cos(max_angle) - 1e-12
    if return_rejected:
        return vertices, faces[keep], faces[~keep]
    return vertices, faces[keep]


def grid_triangles(index, vertices):
    """The triangles of every grid square, before orientation and tests.

    ``index`` (H, W) holds each cell's vertex (-1 where empty). A square
    ``a b / c d`` (a = (r, c), d = (r+1, c+1)) with four valid corners is
    cut along its shorter diagonal; one with three gives one triangle.

    Parameters
    ----------
    index : ndarray of int, shape (H, W)
        Each cell's vertex index, -1 at empty cells.
    vertices : ndarray, shape (n, 3)
        The vertices ``index`` points into.

    Returns
    -------
    faces : ndarray of int64, shape (m, 3)
        Not yet oriented, no edge test.
    """
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, :-1].ravel(), index[1:, 1:].ravel()
    corners = np.stack([a, b, d, c], axis=1)      # around the square
    count = (corners >= 0).sum(axis=1)

    a, b, d, c = corners[count == 4].T
    ad = np.linalg.norm(vertices[a] - vertices[d], axis=1)
    bc = np.linalg.norm(vertices[b] - vertices[c], axis=1)
    cut_ad = (ad <= bc)[:, None]
    first = np.where(cut_ad, np.stack([a, b, d], 1), np.stack([a, b, c], 1))
    second = np.where(cut_ad, np.stack([a, d, c], 1), np.stack([b, d, c], 1))

    three = corners[count == 3]
    single = three[three >= 0].reshape(-1, 3)     # drop the missing corner
    return np.concatenate([first, second, single]).astype(np.int64)


def pixel_normals(range_image, *, faces=None):
    """Unit normals at the valid cells, from the triangulation, facing the scanner.

    Each vertex normal is the area-weighted mean of the normals of the
    triangles around it (the sum of their cross products).

    Parameters
    ----------
    range_image : RangeImage
    faces : array_like, shape (m, 3), optional
        Triangles into the valid points (as :func:`triangulate` returns);
        by default ``triangulate(range_image)``'s.

    Returns
    -------
    normals : ndarray of float64, shape (H, W, 3)
        In the frame of the points; NaN at empty cells and at cells that no
        triangle uses.

    Raises
    ------
    ValueError
        If ``faces`` does not index the valid points.
    """

    _check_range_image(range_image)
    vertices = range_image.valid_points()
    if faces is None:
        _, faces = triangulate(range_image)
    faces = as_faces(faces, n_vertices=len(vertices))
    unit = vertex_normals(vertices, faces)
    unit[~unit.any(axis=1)] = np.nan
    sight = _sight_lines(range_image, vertices)
    with np.errstate(invalid="ignore"):
        unit = np.where(np.einsum("ij,ij->i", unit, sight)[:, None] > 0, -unit, unit)
    normals = np.full(range_image.points.shape, np.nan)
    normals[range_image.valid] = unit
    return normals


def confidence(range_image, *, faces=None, boundary_taper=5.0,
               normals=None):
    """Per-cell confidence: view angle times a taper toward the boundary.

    The weight of a cell is ``cos(theta) * taper``: ``theta`` the angle
    between the surface normal there and the reversed line of sight (a
    triangulation scanner measures a surface seen face-on best, and one seen
    obliquely worst), and ``taper = min(1, d / boundary_taper)`` with ``d``
    the distance, in cells, from the cell to the nearest cell on the boundary
    of the triangulated region (a cell on a boundary edge, or no triangle at
    all). Points near the edge of what a scanner saw are the least reliable,
    and letting their weight fall to zero there makes merged scans blend
    without seams (Turk and Levoy 1994 [2]_, Curless and Levoy 1996).

    Parameters
    ----------
    range_image : RangeImage
    faces : array_like, shape (m, 3), optional
        Triangles into the valid points; by default
        ``triangulate(range_image)``'s.
    boundary_taper : float, optional
        The distance in cells over which the weight rises from 0 at the
        boundary to full weight; 0 switches the taper off (cells used by
        no triangle still get weight 0).
    normals : array_like, shape (H, W, 3), optional
        Normals per cell to use instead of :func:`pixel_normals`.

    Returns
    -------
    weights : ndarray of float64, shape (H, W)
        In ``[0, 1]``; 0 at empty cells, at cells no triangle uses and on
        the boundary of the triangulation.

    Raises
    ------
    TypeError
        If ``faces`` does not hold integer indices.
    ValueError
        If ``boundary_taper`` is negative, ``faces`` does not index the
        valid points, or the normals have the wrong shape.

    Examples
    --------
    >>> x, y = np.meshgrid(np.arange(12.0), np.arange(12.0))
    >>> image = RangeImage(np.dstack([x, y, np.zeros_like(x)]))
    >>> w = confidence(image, boundary_taper=2)
    >>> float(w[0, 0]), float(w[1, 1]), float(w[6, 6])
    (0.0, 0.5, 1.0)
    """


    _check_range_image(range_image)
    boundary_taper = as_number(boundary_taper, "boundary_taper", low=0)
    valid = range_image.valid
    vertices = range_image.valid_points()
    if faces is None:
        _, faces = triangulate(range_image)
    faces = as_faces(faces, n_vertices=len(vertices))
    if normals is None:
        normals = pixel_normals(range_image, faces=faces)
    normals = np.asarray(normals, dtype=np.float64)
    if normals.shape != range_image.points.shape:
        raise ValueError(f"normals must have shape {range_image.points.shape},"
                         f" got {normals.shape}")

    # cos(theta): the normal against the reversed line of sight
    sight = _sight_lines(range_image, vertices)
    with np.errstate(invalid="ignore"):
        cosine = np.abs(np.einsum("ij,ij->i", normals[valid], sight))
    cosine = np.where(np.isfinite(cosine), np.clip(cosine, 0.0, 1.0), 0.0)

    # the taper: distance in cells to the boundary of the triangulation
    used = np.zeros(len(vertices), dtype=bool)
    used[faces.ravel()] = True
    inside = used.copy()
    inside[mesh.boundary_edges(faces).ravel()] = False
    if boundary_taper > 0:
        grid = np.zeros(valid.shape, dtype=bool)
        grid[valid] = inside
        # padded with zeros: the frame of the image is boundary too
        distance = distance_transform_edt(np.pad(grid, 1))[1:-1, 1:-1]
        taper = np.minimum(1.0, distance[valid] / boundary_taper)
    else:
        taper = used.astype(np.float64)

    weights = np.zeros(valid.shape)
    weights[valid] = np.clip(cosine * taper, 0.0, 1.0)
    return weights
