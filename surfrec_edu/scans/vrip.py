"""Volumetric merging of range images (Curless and Levoy, 1996).

Each range image is turned into a signed distance along its lines of sight:
for a point in space, how far in front of (positive) or behind (negative)
the scanned surface it lies, measured along the ray through it. The scans
are merged by a weighted running average of these distances on a voxel
grid, ``D``, with the summed weight ``W`` beside it; the merged surface is
the zero set of ``D``, extracted with marching cubes. Along every ray this
zero set is the weighted least-squares fit of the scans' depths.

Space carving labels every voxel *unseen* (no scan says anything about it),
*empty* (some scanner looked through it) or *near the surface* (``W > 0``).
Hole filling extracts, besides the zero set of ``D``, the surface between
unseen and empty voxels: it closes holes the scanners could not see into
with a surface that lies as far out as the observations allow.

The building blocks, in the order :func:`merge` uses them:

* :class:`Grid`: the voxel grid (origin, spacing, shape);
* :func:`depth_map`: a range image resampled into an orthographic depth map
  on a regular pixel grid perpendicular to the lines of sight, by
  rasterising its triangulation (no interpolation across depth
  discontinuities), with per-pixel confidence and the pixels where the
  scanner saw nothing;
* :func:`line_of_sight_distance` and :func:`ramp_weight`: one scan's signed
  distance and weight at any points;
* :func:`integrate`: the cumulative ``D`` and ``W``; :func:`carve`: the
  voxel states; :func:`extraction_field`: the field marching cubes sees;
* :func:`merge`: all of it, range images in, mesh out.

References
----------
.. [1] B. Curless and M. Levoy, "A volumetric method for building complex
   models from range images", SIGGRAPH 1996.
.. [2] G. Turk and M. Levoy, "Zippered polygon meshes from range images",
   SIGGRAPH 1994.
.. [3] W. E. Lorensen and H. E. Cline, "Marching cubes: a high resolution
   3D surface construction algorithm", SIGGRAPH 1987.
"""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy import ndimage

from .._validation import as_integer, as_number, as_points, as_positive
from . import range_images
from .marching_cubes import isosurface
from .range_images import RangeImage
from .scanner import rasterize_mesh

__all__ = [
    "MAX_VOXELS",
    "UNSEEN",
    "EMPTY",
    "NEAR",
    "Grid",
    "DepthMap",
    "depth_map",
    "line_of_sight_distance",
    "ramp_weight",
    "CONSISTENT",
    "contradicted_cells",
    "accumulate",
    "integrate",
    "carve",
    "extraction_field",
    "clean_solid",
    "Merge",
    "merge",
]

#: Voxel states of space carving.
UNSEEN, EMPTY, NEAR = 0, 1, 2

#: The largest grid, in voxels (1024 cubed): the merge keeps several float32
#: and byte volumes of this size, about 20 GB; a larger grid is refused
#: before NumPy tries to allocate it.
MAX_VOXELS = 1024 ** 3


# --------------------------------------------------------------------------- the grid


@dataclass(frozen=True, eq=False)
class Grid:
    """A regular grid of voxel centres with cubic cells.

    Voxel ``(i, j, k)`` sits at ``origin + spacing * (i, j, k)``.

    Parameters
    ----------
    origin : array_like, shape (3,)
        The centre of voxel ``(0, 0, 0)``.
    spacing : float
        The distance between neighbouring voxel centres, positive.
    shape : tuple of int, length 3
        Voxels along x, y and z, each at least 2.

    Raises
    ------
    ValueError
        If the origin is not three finite numbers, the spacing is not
        positive, a side has fewer than 2 voxels, or the grid has more than
        ``MAX_VOXELS`` voxels.

    Examples
    --------
    >>> grid = Grid.fit([[0, 0, 0], [1, 2, 0.5]], resolution=21, margin=0.0)
    >>> grid.shape, float(grid.spacing)
    ((11, 21, 6), 0.1)
    """

    origin: np.ndarray
    spacing: float
    shape: tuple

    def __post_init__(self):
        origin = np.array(self.origin, dtype=np.float64)
        if origin.shape != (3,) or not np.all(np.isfinite(origin)):
            raise ValueError(f"origin must be three finite numbers, got {self.origin!r}")
        spacing = float(self.spacing)
        if not spacing > 0 or not np.isfinite(spacing):
            raise ValueError(f"spacing must be positive, got {self.spacing!r}")
        shape = tuple(int(s) for s in self.shape)
        if len(shape) != 3 or min(shape) < 2 or any(s != t for s, t in zip(shape, self.shape)):
            raise ValueError(f"shape must be three integers of at least 2 (a volume of at least "
                             f"2 x 2 x 2 voxels), got {self.shape!r}")
        voxels = shape[0] * shape[1] * shape[2]
        if voxels > MAX_VOXELS:
            raise ValueError(f"a grid of {shape[0]} x {shape[1]} x {shape[2]} = {voxels:.3g} voxels "
                             f"is larger than MAX_VOXELS = {MAX_VOXELS:.3g}; use a coarser grid")
        object.__setattr__(self, "origin", origin)
        object.__setattr__(self, "spacing", spacing)
        object.__setattr__(self, "shape", shape)

    @classmethod
    def fit(cls, points, resolution=256, *, margin=0.05):
        """The grid with ``resolution`` voxels along the longest side of a box.

        Parameters
        ----------
        points : array_like, shape (n, 3)
            Points the grid must contain (for example every scanned point).
        resolution : int, optional
            Voxels along the longest side of the grown box, at least 2.
        margin : float, optional
            Grow the bounding box by this fraction of its longest side on
            every side, so that the surface stays inside the grid.

        Returns
        -------
        Grid
            Centred on the box.

        Raises
        ------
        ValueError
            If there are no points, a resolution below 2, a negative margin,
            all points coincide, or the grid would exceed ``MAX_VOXELS``.
        """
        points = as_points(points, dim=3, name="points")
        resolution = as_integer(resolution, "resolution", minimum=2)
        margin = as_number(margin, "margin", low=0)
        lower, upper = points.min(axis=0), points.max(axis=0)
        longest = (upper - lower).max()
        if longest == 0:
            raise ValueError("all points coincide: a grid around them has no size")
        lower, upper = lower - margin * longest, upper + margin * longest
        spacing = (upper - lower).max() / (int(resolution) - 1)
        shape = np.maximum(np.ceil((upper - lower) / spacing - 1e-9).astype(int) + 1, 2)
        origin = 0.5 * (lower + upper) - 0.5 * spacing * (shape - 1)
        return cls(origin, spacing, tuple(int(s) for s in shape))

    def axes(self):
        """The voxel coordinates along x, y and z: three 1D arrays."""
        return tuple(self.origin[a] + self.spacing * np.arange(self.shape[a]) for a in range(3))

    def points(self):
        """Every voxel centre, shape ``shape + (3,)``."""
        return np.stack(np.meshgrid(*self.axes(), indexing="ij"), axis=-1)


# --------------------------------------------------------------------------- one scan


class DepthMap(NamedTuple):
    """A range image as an orthographic depth map in its own viewing frame.

    A world point ``q`` has viewing coordinates ``r = rotation @ q``: the
    lines of sight run along ``-r_z`` (the scanner looks from +z), and its
    pixel is ``((r_x - offset[0]) / pixel, (r_y - offset[1]) / pixel)``
    (column, row), pixel centres at integers.

    Attributes
    ----------
    rotation : ndarray, shape (3, 3)
        World to viewing frame.
    offset : ndarray, shape (2,)
        Viewing ``(x, y)`` of pixel ``(0, 0)``.
    pixel : float
        Pixel size (world units).
    depth : ndarray, shape (h, w)
        Viewing ``z`` of the scanned surface at each pixel, NaN where no
        triangle of the scan covers it.
    confidence : ndarray, shape (h, w)
        The scan's confidence, interpolated like the depth (0 where NaN).
    cell_map : ndarray, shape (2, 4)
        The affine map from viewing ``(x, y, z, 1)`` to the range grid's
        ``(row, column)``, fitted to the valid cells.
    free : ndarray of bool, shape (H, W)
        Range grid cells through which the scanner saw nothing at all: empty
        cells connected to the grid's border through empty cells (unless
        ``enclosed_free``, a hole enclosed by valid cells is taken for a
        dropout, not free space) and farther than the carving margin from
        every valid cell.
    """

    rotation: np.ndarray
    offset: np.ndarray
    pixel: float
    depth: np.ndarray
    confidence: np.ndarray
    cell_map: np.ndarray
    free: np.ndarray


def _viewing_rotation(image):
    """World-to-viewing rotation: lines of sight along -z, grid columns along +x."""
    pose_rotation = image.pose[:3, :3]
    down = pose_rotation @ image.view_direction         # line of sight, world frame
    z = -down
    points = image.points @ pose_rotation.T             # NaN stays NaN
    steps = (points[:, 1:] - points[:, :-1]).reshape(-1, 3)
    steps = steps[np.isfinite(steps).all(axis=1)]
    x = np.median(steps, axis=0) if len(steps) else np.zeros(3)
    x = x - (x @ z) * z
    if np.linalg.norm(x) < 1e-12 * max(1.0, np.abs(steps).max(initial=0.0)):
        helper = np.eye(3)[np.argmin(np.abs(z))]
        x = helper - (helper @ z) * z
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z])


def _rasterise(xy, z, values, triangles, shape):
    """Depth (max z wins) and interpolated values of triangles on pixel
    centres: the scanner's z-buffer (:func:`scanner.rasterize_mesh`), then
    the values interpolated over the triangle each pixel sees."""
    h, w = shape
    points = np.column_stack([xy, z])
    depth, face = rasterize_mesh(points, triangles, np.arange(w, dtype=np.float64),
                                 np.arange(h, dtype=np.float64))
    value = np.zeros(h * w)
    covered = np.flatnonzero(face.ravel() >= 0)
    corners = triangles[face.ravel()[covered]]            # (k, 3)
    t = xy[corners]
    pixel = np.column_stack([covered % w, covered // w]).astype(np.float64)
    e1, e2, r = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0], pixel - t[:, 0]
    den = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
    l1 = (r[:, 0] * e2[:, 1] - e2[:, 0] * r[:, 1]) / den
    l2 = (e1[:, 0] * r[:, 1] - r[:, 0] * e1[:, 1]) / den
    bary = np.column_stack([1 - l1 - l2, l1, l2])
    value[covered] = np.einsum("ij,ij->i", bary, values[corners])
    return depth, value.reshape(h, w)


def _check_image(image, name="range image"):
    if not isinstance(image, RangeImage):
        raise TypeError(f"{name} must be a RangeImage, got {type(image).__name__}")
    if image.sensor_origin is not None:
        raise ValueError(f"{name} {image.name!r} is perspective (it has a sensor_origin); "
                         "vrip handles orthographic range images only")


def depth_map(image, *, pixel_size=None, max_edge=None, confidence=None, free_margin=4,
              enclosed_free=False):
    """Resample a range image into an orthographic depth map.

    The range grid is triangulated (each quad split along its shorter
    diagonal; triangles with an edge longer than ``max_edge`` span a depth
    discontinuity and are dropped), and the triangles are rasterised onto a
    regular pixel grid perpendicular to the lines of sight: every pixel
    centre inside a triangle gets the depth and the confidence interpolated
    linearly over that triangle. Depth is never interpolated across a
    dropped triangle, so pixels over discontinuities stay empty.

    Parameters
    ----------
    image : RangeImage
        An orthographic range image (no ``sensor_origin``).
    pixel_size : float, optional
        The depth map's pixel size; by default the median distance between
        horizontally neighbouring valid cells (0.5 mm for the Stanford
        scans).
    max_edge : float, optional
        The longest triangle edge kept, passed to
        :func:`surfrec_edu.range_images.triangulate` (whose default is 4
        grid spacings, 3 mm for the Stanford scans).
    confidence : array_like, shape (H, W), optional
        Per-cell weights; by default :func:`surfrec_edu.range_images.confidence`
        (the cosine between the line of sight and the surface normal,
        tapered to zero toward the scan's boundary).
    free_margin : int, optional
        Empty grid cells closer than this many cells to a valid cell are not
        counted as free space (the silhouette is uncertain).
    enclosed_free : bool, optional
        Whether empty cells enclosed by valid ones count as free space. By
        default they do not: from one view a dropout (a dark or shiny spot)
        looks just like a hole through the object. Set it for objects known
        to have holes and no dropouts, such as a simulated torus seen along
        its axis.

    Returns
    -------
    DepthMap

    Raises
    ------
    TypeError
        If ``image`` is not a RangeImage.
    ValueError
        If it is perspective, has no triangle after the discontinuity test,
        the confidence has the wrong shape, or a size is not positive.

    Examples
    --------
    >>> grid = np.stack(np.meshgrid(np.arange(4.0), np.arange(3.0)), -1)
    >>> points = np.concatenate([grid, np.ones((3, 4, 1))], axis=2)
    >>> dm = depth_map(RangeImage(points))
    >>> dm.depth.shape, int(np.isfinite(dm.depth).sum())  # 2 empty pixels around
    ((7, 8), 12)
    >>> float(np.nanmax(dm.depth))
    1.0
    """
    _check_image(image)
    rotation = _viewing_rotation(image)
    pose_rotation, translation = image.pose[:3, :3], image.pose[:3, 3]
    world = image.points @ pose_rotation.T + translation
    view = world @ rotation.T                             # (H, W, 3), NaN stays NaN
    valid = image.valid
    if pixel_size is None:
        steps = np.linalg.norm(view[:, 1:] - view[:, :-1], axis=2)
        steps = steps[np.isfinite(steps) & (steps > 0)]
        if len(steps) == 0:
            raise ValueError(f"range image {image.name!r} has no two neighbouring valid cells; "
                             "give pixel_size")
        pixel_size = float(np.median(steps))
    pixel_size = as_positive(pixel_size, "pixel_size")
    max_edge = as_positive(max_edge, "max_edge", allow_none=True)
    _, faces = range_images.triangulate(image, max_edge=max_edge)
    if len(faces) == 0:
        raise ValueError(f"range image {image.name!r} has no triangle after the depth "
                         "discontinuity test: nothing to merge")
    if confidence is None:
        confidence = range_images.confidence(image, faces=faces)
    conf = np.asarray(confidence, dtype=np.float64)
    if conf.shape != image.shape:
        raise ValueError(f"confidence must have the range image's shape {image.shape}, "
                         f"got {conf.shape}")
    conf = np.where(valid, np.nan_to_num(conf), 0.0)
    triangles = np.flatnonzero(valid)[faces]              # flat grid indices
    flat = view.reshape(-1, 3)
    used = np.unique(triangles)
    lower = flat[used, :2].min(axis=0) - 2 * pixel_size
    upper = flat[used, :2].max(axis=0) + 2 * pixel_size
    shape = tuple(np.ceil((upper - lower)[::-1] / pixel_size).astype(int) + 1)
    xy = np.where(np.isfinite(flat[:, :2]), (flat[:, :2] - lower) / pixel_size, 0.0)
    depth, confidence_map = _rasterise(xy, np.nan_to_num(flat[:, 2]), conf.ravel(),
                                       triangles, shape)
    # The range grid's own geometry, for carving: (row, col) from (x, y, z, 1).
    rows, cols = np.nonzero(valid)
    design = np.column_stack([view[valid], np.ones(len(rows))])
    cell_map = np.linalg.lstsq(design, np.column_stack([rows, cols]).astype(float), rcond=None)[0].T
    if enclosed_free:
        free = ~valid
    else:
        labels, _ = ndimage.label(~valid)
        border = np.unique(np.concatenate([labels[0], labels[-1], labels[:, 0], labels[:, -1]]))
        free = np.isin(labels, border[border > 0])
    free &= ndimage.distance_transform_edt(~valid) > free_margin
    return DepthMap(rotation, lower, pixel_size, depth, confidence_map, cell_map, free)


def _project(dm, points):
    """Pixel coordinates (u, v) and viewing z of world points (..., 3)."""
    r = points @ dm.rotation.T
    return (r[..., 0] - dm.offset[0]) / dm.pixel, (r[..., 1] - dm.offset[1]) / dm.pixel, r[..., 2]


def _bilinear(dm, u, v, max_jump):
    """Bilinear depth and confidence at pixel coordinates; NaN where a corner is
    empty or the four corners differ by more than ``max_jump`` in depth."""
    h, w = dm.depth.shape
    u0, v0 = np.floor(u).astype(np.int64), np.floor(v).astype(np.int64)
    inside = (u0 >= 0) & (v0 >= 0) & (u0 < w - 1) & (v0 < h - 1)
    u0, v0 = np.where(inside, u0, 0), np.where(inside, v0, 0)
    fu, fv = u - u0, v - v0
    flat_d, flat_c = dm.depth.ravel(), dm.confidence.ravel()
    corners = v0 * w + u0
    ids = np.stack([corners, corners + 1, corners + w, corners + w + 1])
    d = flat_d[ids]
    c = flat_c[ids]
    weights = np.stack([(1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv])
    depth = np.einsum("k...,k...->...", weights, d)
    conf = np.einsum("k...,k...->...", weights, c)
    bad = ~inside | np.isnan(depth) | ((d.max(axis=0) - d.min(axis=0)) > max_jump)
    return np.where(bad, np.nan, depth), np.where(bad, 0.0, conf)


def line_of_sight_distance(dm, points, *, max_jump=None):
    """One scan's signed distance along its lines of sight, at any points.

    The distance is ``z - depth``: the point's viewing height minus the
    scanned surface's depth on the same line of sight, positive in front of
    the surface (between it and the scanner), negative behind it. The depth
    is interpolated bilinearly between the four nearest pixels, and refused
    (NaN) where one of them is empty or they straddle a depth discontinuity.

    Parameters
    ----------
    dm : DepthMap
    points : array_like, shape (n, 3)
        World points.
    max_jump : float, optional
        The largest depth difference among the four pixels that is still
        interpolated; by default 5 pixel sizes.

    Returns
    -------
    distance : ndarray, shape (n,)
        NaN where the line of sight through the point meets no surface.
    confidence : ndarray, shape (n,)
        The scan's confidence there (0 where the distance is NaN).

    Examples
    --------
    >>> grid = np.stack(np.meshgrid(np.arange(4.0), np.arange(3.0)), -1)
    >>> points = np.concatenate([grid, np.ones((3, 4, 1))], 2)
    >>> dm = depth_map(RangeImage(points))
    >>> d, c = line_of_sight_distance(dm, [[1.5, 1.2, 3.0], [1.5, 1.2, 0.0]])
    >>> d.tolist()
    [2.0, -1.0]
    """
    points = as_points(points, dim=3, name="points")
    max_jump = 5.0 * dm.pixel if max_jump is None else float(max_jump)
    u, v, z = _project(dm, points)
    depth, conf = _bilinear(dm, u, v, max_jump)
    return z - depth, conf


def ramp_weight(distance, truncation):
    """Curless and Levoy's weight profile along a line of sight.

    Full weight from the truncation distance in front of the surface to
    half of it behind, then a linear ramp down to zero at ``-truncation``;
    zero outside ``[-truncation, truncation]`` (and where the distance is
    NaN). Behind the surface the scan's information fades: it only knows
    that the surface it saw is there, not how thick the object is.

    Parameters
    ----------
    distance : array_like
        Signed distances along the line of sight (positive in front).
    truncation : float
        The half-width of the band, positive.

    Returns
    -------
    ndarray, the shape of ``distance``
        Weights in ``[0, 1]``.

    Examples
    --------
    >>> ramp_weight([-1.0, -0.75, -0.5, 0.0, 1.0, 1.5], 1.0).tolist()
    [0.0, 0.5, 1.0, 1.0, 1.0, 0.0]
    """
    truncation = as_positive(truncation, "truncation")
    d = np.asarray(distance, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        ramp = np.clip((d + truncation) / (0.5 * truncation), 0.0, 1.0)
        ramp[~(np.abs(d) <= truncation)] = 0.0
    return ramp


# --------------------------------------------------------------------------- many scans on a grid


def _as_depth_maps(images, options):
    if isinstance(images, (RangeImage, DepthMap)):
        images = [images]
    images = list(images)
    if not images:
        raise ValueError("no range images to merge")
    maps = []
    for number, image in enumerate(images):
        if isinstance(image, DepthMap):
            maps.append(image)
        else:
            _check_image(image, name=f"range image {number}")
            maps.append(depth_map(image, **options))
    return maps


def _check_grid(grid):
    if not isinstance(grid, Grid):
        raise TypeError(f"grid must be a vrip.Grid, got {type(grid).__name__}")
    return grid


def _truncation(truncation, grid):
    if truncation is None:
        return 4.0 * grid.spacing
    truncation = as_positive(truncation, "truncation")
    return truncation


def _affine_in_index(grid, row_of_world, constant):
    """Coefficients (c0, ci, cj, ck) of ``row_of_world @ q + constant`` in voxel indices."""
    return (row_of_world @ grid.origin + constant, *(grid.spacing * row_of_world))


def _evaluate(coef, i, j, k):
    c0, ci, cj, ck = (np.float32(c) for c in coef)
    return (c0 + ci * i[:, None, None]) + (cj * j[None, :, None] + ck * k[None, None, :])


#: The default carving rule: free pixels carve unless other scans contradict them.
CONSISTENT = "consistent"


def _carve_flags(carve_free, n):
    """Per scan: True (trust free pixels), False, or CONSISTENT (check them)."""
    if isinstance(carve_free, str):
        if carve_free != CONSISTENT:
            raise ValueError(f"carve_free must be True, False, {CONSISTENT!r} or one "
                             f"flag per range image, got {carve_free!r}")
        return [CONSISTENT] * n
    if isinstance(carve_free, (bool, np.bool_)):
        return [bool(carve_free)] * n
    flags = [bool(f) for f in carve_free]
    if len(flags) != n:
        raise ValueError(f"carve_free has {len(flags)} entries for {n} range images")
    return flags


def _frame_index(u, v, w, h):
    """Flat index of the nearest pixel in a (h + 2, w + 2) map with a frame."""
    col = np.clip(u + np.float32(1.5), 0, w + 1).astype(np.int32)
    row = np.clip(v + np.float32(1.5), 0, h + 1).astype(np.int32)
    return row * np.int32(w + 2) + col


def _projections(dm, grid):
    """Affine coefficients of a scan's pixel (u, v), viewing z and grid cell
    (row, column) in voxel indices."""
    R, pixel = dm.rotation, dm.pixel
    cu = _affine_in_index(grid, R[0] / pixel, -dm.offset[0] / pixel)
    cv = _affine_in_index(grid, R[1] / pixel, -dm.offset[1] / pixel)
    cz = _affine_in_index(grid, R[2], 0.0)
    cell = dm.cell_map[:, :3] @ R          # (row, col) from world q
    crow = _affine_in_index(grid, cell[0], dm.cell_map[0, 3])
    ccol = _affine_in_index(grid, cell[1], dm.cell_map[1, 3])
    return cu, cv, cz, crow, ccol


def _free_carving(dm, free, coefficients, i, j, k, ahead):
    """Voxels of one slab on lines of sight through ``free`` cells that met
    nothing, no deeper than the scanner is known to reach."""
    H, Wc = free.shape
    _, _, cz, crow, ccol = coefficients
    free_map = np.pad(free, 1, constant_values=False).ravel()
    # A line of sight that met nothing is free only as far as the
    # scanner is known to reach: its farthest measured depth.
    reach = np.float32(np.nanmin(dm.depth))
    cells = _frame_index(_evaluate(ccol, i, j, k), _evaluate(crow, i, j, k), Wc, H)
    return free_map[cells] & np.isnan(ahead) & (_evaluate(cz, i, j, k) >= reach)


def _slabs(grid, chunk):
    """Voxel index arrays (i, j, k) of slabs of about ``chunk`` voxels."""
    nx, ny, nz = grid.shape
    j = np.arange(ny, dtype=np.float32)
    k = np.arange(nz, dtype=np.float32)
    step = max(1, chunk // (ny * nz))
    for start in range(0, nx, step):
        yield start, np.arange(start, min(nx, start + step), dtype=np.float32), j, k


def _padded_depth(dm):
    return np.pad(dm.depth.astype(np.float32), 1, constant_values=np.nan).ravel()


def _ahead(dm, coefficients, depth, i, j, k):
    """Viewing z of the voxels, their pixel (u, v) and their height above the
    surface on their nearest pixel (NaN: no surface)."""
    h, w = dm.depth.shape
    cu, cv, cz = coefficients[:3]
    u, v, z = (_evaluate(c, i, j, k) for c in (cu, cv, cz))
    return u, v, z, z - depth[_frame_index(u, v, w, h)]


def contradicted_cells(dm, grid, D, W):
    """Range grid cells whose line of sight crosses the inside of a surface
    other scans saw (voxels with ``W > 0`` and ``D < 0``).

    Such a cell met nothing, yet other scans saw surface on its line of
    sight: it is a dropout (dark material, out of the scanner's working
    range), not free space.

    Parameters
    ----------
    dm : DepthMap
    grid : Grid
    D, W : ndarray, shape grid.shape
        The cumulative distance and weight of all the scans.

    Returns
    -------
    ndarray of bool, shape dm.free.shape
        True at the range grid cells such a voxel projects to, spread over
        the voxel's footprint (``spacing / pixel`` cells around).
    """
    return _contradicted(dm, grid, _inside_points(grid, D, W))


def _inside_points(grid, D, W):
    """World positions of the voxels just behind a seen surface."""
    inside = np.argwhere((W > 0) & (D < 0))
    return (grid.origin + grid.spacing * inside).astype(np.float32)


def _contradicted(dm, grid, world):
    """:func:`contradicted_cells` from the inside voxels' positions."""
    if len(world) == 0:
        return np.zeros(dm.free.shape, dtype=bool)
    affine = dm.cell_map[:, :3] @ dm.rotation
    cell = world @ affine.T.astype(np.float32) + dm.cell_map[:, 3].astype(np.float32)
    H, Wc = dm.free.shape
    row, col = np.rint(cell).astype(np.int64).T
    ok = (row >= 0) & (row < H) & (col >= 0) & (col < Wc)
    hit = np.zeros(dm.free.shape, dtype=bool)
    hit[row[ok], col[ok]] = True
    # A voxel covers about (spacing / pixel)^2 cells: spread each hit over it.
    reach = int(np.ceil(grid.spacing / dm.pixel))
    return ndimage.maximum_filter(hit, size=2 * reach + 1)


def accumulate(maps, grid, truncation, *, carve, carve_free=CONSISTENT,
               chunk=1 << 20):
    """The cumulative ``D`` and ``W`` and the carved voxels, scan by scan.

    Every voxel is projected into each scan (affine maps, evaluated by
    broadcasting); those within the band around the scan's surface get a
    share of the running average, those well in front of it are empty.
    Lines of sight that met nothing carve too: for scans trusted outright
    (``True``) in the same pass; for checked ones (:data:`CONSISTENT`) in
    a second pass, once every scan's ``D`` and ``W`` say where the surface
    is (:func:`contradicted_cells`).

    Parameters
    ----------
    maps : list of DepthMap
    grid : Grid
    truncation : float
        The half-width of the band.
    carve : bool
        Label empty voxels.
    carve_free : bool, "consistent" or sequence of them, optional
        See :func:`carve`.
    chunk : int, optional
        Voxels evaluated at once (memory against speed).

    Returns
    -------
    D, W : ndarray of float32, shape grid.shape
    empty : ndarray of bool, shape grid.shape, or None without ``carve``
    """
    D = np.zeros(grid.shape, dtype=np.float32)
    W = np.zeros(grid.shape, dtype=np.float32)
    empty = np.zeros(grid.shape, dtype=bool) if carve else None
    flags = _carve_flags(carve_free, len(maps))
    for dm, trust_free in zip(maps, flags):
        coefficients = _projections(dm, grid)
        depth = _padded_depth(dm)
        # Carve from a little inside the band, so that no unseen shell
        # is left between the band and the carved space.
        slack = 2.0 * dm.pixel
        front = np.float32(max(truncation - slack, 0.5 * truncation))
        for start, i, j, k in _slabs(grid, chunk):
            u, v, z, ahead = _ahead(dm, coefficients, depth, i, j, k)
            _update_band(dm, D, W, start, (u, v, z, ahead), truncation)
            if carve:
                with np.errstate(invalid="ignore"):
                    seen_through = ahead > front  # NEAR wins where W > 0
                if trust_free is True:
                    seen_through |= _free_carving(dm, dm.free, coefficients,
                                                  i, j, k, ahead)
                empty[start:start + len(i)] |= seen_through
    if carve and CONSISTENT in flags:
        inside = _inside_points(grid, D, W)
        for dm, trust_free in zip(maps, flags):
            if trust_free == CONSISTENT:
                free = dm.free & ~_contradicted(dm, grid, inside)
                _carve_from(dm, grid, free, empty, chunk)
    return D, W, empty


def _update_band(dm, D, W, start, projected, truncation):
    """Add one scan's distances in the band to the running average of a slab
    starting at voxel row ``start``."""
    u, v, z, ahead = projected
    ny, nz = D.shape[1:]
    Df, Wf = D.reshape(-1), W.reshape(-1)
    with np.errstate(invalid="ignore"):
        band = np.abs(ahead) <= truncation + 2.0 * dm.pixel
    local = np.flatnonzero(band)
    if not len(local):
        return
    surface, conf = _bilinear(dm, u.ravel()[local].astype(np.float64),
                              v.ravel()[local].astype(np.float64),
                              5.0 * dm.pixel)
    d = z.ravel()[local] - surface
    weight = conf * ramp_weight(d, truncation)
    keep = weight > 0
    ids = local[keep] + start * ny * nz
    w_old, w_add = Wf[ids], weight[keep]
    d = np.clip(d[keep], -truncation, truncation)
    Df[ids] = (Df[ids] * w_old + d * w_add) / (w_old + w_add)
    Wf[ids] = w_old + w_add


def _carve_from(dm, grid, free, empty, chunk):
    """Mark the voxels on lines of sight through ``free`` cells as empty.

    The same test as :func:`_free_carving`, evaluated only at the voxels
    not yet empty whose cell is free, with the same float32 arithmetic.
    """
    if not free.any():
        return
    h, w = dm.depth.shape
    H, Wc = free.shape
    cu, cv, cz, crow, ccol = _projections(dm, grid)
    depth = _padded_depth(dm)
    free_map = np.pad(free, 1, constant_values=False).ravel()
    reach = np.float32(np.nanmin(dm.depth))
    ny, nz = grid.shape[1:]
    flat = empty.reshape(-1)
    for start, i, j, k in _slabs(grid, chunk):
        # Only voxels not yet empty can change.
        todo = np.flatnonzero(~flat[start * ny * nz:(start + len(i)) * ny * nz])
        ii, jj, kk = np.unravel_index(todo, (len(i), ny, nz))
        ii, jj, kk = i[ii], j[jj], k[kk]
        cells = _frame_index(_evaluate_at(ccol, ii, jj, kk),
                             _evaluate_at(crow, ii, jj, kk), Wc, H)
        over = free_map[cells]
        hit, ii, jj, kk = todo[over], ii[over], jj[over], kk[over]
        if not len(hit):
            continue
        u, v, z = (_evaluate_at(c, ii, jj, kk) for c in (cu, cv, cz))
        ahead = z - depth[_frame_index(u, v, w, h)]
        carved = np.isnan(ahead) & (z >= reach)
        flat[hit[carved] + start * ny * nz] = True


def _evaluate_at(coef, i, j, k):
    """:func:`_evaluate` at given voxels: the same float32 operations."""
    c0, ci, cj, ck = (np.float32(c) for c in coef)
    return (c0 + ci * i) + (cj * j + ck * k)


def integrate(range_images, grid, *, truncation=None, **depth_map_options):
    """The cumulative signed distance ``D`` and weight ``W`` of range images.

    For every voxel ``x`` and scan ``i`` with signed distance ``d_i(x)``
    along the scan's line of sight (:func:`line_of_sight_distance`) and
    weight ``w_i(x) = confidence_i(x) * ramp(d_i(x))`` (:func:`ramp_weight`),

    ``D(x) = sum_i w_i d_i / sum_i w_i``, ``W(x) = sum_i w_i``,

    computed as a running average, one scan at a time, touching only the
    voxels within ``truncation`` of each scan's surface. Distances are
    clamped to ``[-truncation, truncation]``.

    Parameters
    ----------
    range_images : RangeImage, DepthMap or sequence of them
        Orthographic range images in one world frame (or their depth maps).
    grid : Grid
    truncation : float, optional
        Half-width of the band around each surface; 4 voxels by default.
    **depth_map_options
        Passed to :func:`depth_map` (``pixel_size``, ``max_edge``,
        ``confidence``, ``free_margin``).

    Returns
    -------
    D : ndarray of float32, shape grid.shape
        0 where ``W`` is 0.
    W : ndarray of float32, shape grid.shape

    Raises
    ------
    TypeError
        If an image is not a RangeImage or the grid not a Grid.
    ValueError
        If there are no images or a truncation is not positive.
    """
    grid = _check_grid(grid)
    maps = _as_depth_maps(range_images, depth_map_options)
    D, W, _ = accumulate(maps, grid, _truncation(truncation, grid), carve=False)
    return D, W


def carve(range_images, grid, *, truncation=None, carve_free=CONSISTENT,
          **depth_map_options):
    """Space carving: the state of every voxel, unseen, empty or near the surface.

    A voxel is *near the surface* (:data:`NEAR`) where some scan gives it
    weight (``W > 0``); otherwise *empty* (:data:`EMPTY`) where some scanner
    looked through it: it lies more than ``truncation`` in front of a
    scanned surface, or on a line of sight that met nothing at all (a free
    cell of :class:`DepthMap`); otherwise *unseen* (:data:`UNSEEN`).

    Parameters
    ----------
    range_images, grid, truncation, **depth_map_options
        As in :func:`integrate`.
    carve_free : bool, "consistent" or sequence of them, optional
        Whether (each) scan carves along the lines of sight that met
        nothing. Lines of sight through dropouts (dark material, or surface
        outside the scanner's working range, such as the bunny's lower body
        seen by the scans from above and below) are not free space. By
        default (``"consistent"``, :data:`CONSISTENT`) a line of sight that
        met nothing carves unless it crosses the inside of a surface the
        other scans saw (``W > 0`` and ``D < 0``): the data decide which
        empty pixels are dropouts (:func:`contradicted_cells`). ``True``
        trusts every empty pixel, ``False`` none. Carving in front of the
        surface is always done.

    Returns
    -------
    state : ndarray of uint8, shape grid.shape
        ``UNSEEN`` (0), ``EMPTY`` (1) or ``NEAR`` (2).
    """
    grid = _check_grid(grid)
    maps = _as_depth_maps(range_images, depth_map_options)
    _, W, empty = accumulate(maps, grid, _truncation(truncation, grid), carve=True,
                              carve_free=carve_free)
    return _states(W, empty)


def _states(W, empty):
    state = np.full(W.shape, UNSEEN, dtype=np.uint8)
    state[empty] = EMPTY
    state[W > 0] = NEAR
    return state


def extraction_field(D, W, state, truncation, *, close=3):
    """The field whose zero set is the merged surface, holes filled.

    ``D`` near the surface; ``+truncation`` (outside) in empty voxels and
    ``-truncation`` (inside) in unseen ones, so that the zero set also runs
    between unseen and empty space: the hole fill.

    Parameters
    ----------
    D, W : ndarray, shape (nx, ny, nz)
        From :func:`integrate`.
    state : ndarray of uint8, shape (nx, ny, nz)
        From :func:`carve`.
    truncation : float
    close : int, optional
        Unseen voxels inside a morphological closing (``close`` steps) of
        the empty voxels together with the front of the surface (``D > 0``)
        are counted as empty: small unseen pockets next to silhouettes and
        grazing surfaces, which carving misses, would otherwise become
        spurious bumps and handles. 0 switches this off.

    Returns
    -------
    field : ndarray of float32, shape (nx, ny, nz)
    """
    D, W, state = np.asarray(D), np.asarray(W), np.asarray(state)
    if not (D.shape == W.shape == state.shape) or D.ndim != 3:
        raise ValueError(f"D, W and state must be 3D arrays of one shape, got {D.shape}, "
                         f"{W.shape} and {state.shape}")
    field = np.where(state == EMPTY, np.float32(truncation), np.float32(-truncation))
    if close > 0:
        # Unseen pockets squeezed between empty space and the front of a
        # surface are carving's blind spots (grazing lines of sight, the
        # silhouette margin), not holes: count them as empty.
        outside = (state == EMPTY) | ((W > 0) & (D > 0))
        closed = ndimage.binary_closing(outside, iterations=int(close), border_value=1)
        field[closed & (state == UNSEEN)] = np.float32(truncation)
    near = W > 0
    field[near] = D[near]
    return field.astype(np.float32, copy=False)


def clean_solid(field):
    """Keep one solid: the largest inside component, with its bubbles filled.

    Inside voxels (``field < 0``) not connected (through faces) to the
    largest inside component are set outside; outside
    voxels not connected (through faces) to the outside component that
    touches the grid's border are set inside. Marching cubes then returns
    one closed surface without floating bits or inner shells.

    Parameters
    ----------
    field : ndarray, shape (nx, ny, nz)

    Returns
    -------
    field : ndarray of float32, shape (nx, ny, nz)
        A cleaned copy; values change sign only in the removed parts (they
        become ``+-max|field|``).

    Raises
    ------
    ValueError
        If ``field`` is not a 3D array of finite numbers.
    """
    field = np.array(field, dtype=np.float32)
    if field.ndim != 3:
        raise ValueError(f"field must be a 3D array, got shape {field.shape}")
    if not np.isfinite(field).all():
        raise ValueError("field contains NaN or infinite values")
    big = np.float32(np.abs(field).max())
    inside = field < 0
    labels, n = ndimage.label(inside)
    if n > 1:
        sizes = np.bincount(labels.ravel())
        sizes[0] = 0
        field[(labels != np.argmax(sizes)) & inside] = big
    outside = field >= 0
    labels, n = ndimage.label(outside)
    if n > 1:
        border = np.concatenate([labels[[0, -1]].ravel(), labels[:, [0, -1]].ravel(),
                                 labels[:, :, [0, -1]].ravel()])
        sizes = np.bincount(border, minlength=n + 1)
        sizes[0] = 0
        field[(labels != np.argmax(sizes)) & outside] = -big
    return field


class Merge(NamedTuple):
    """Everything :func:`merge` computed (with ``return_volumes=True``)."""

    vertices: np.ndarray
    faces: np.ndarray
    grid: Grid
    D: np.ndarray
    W: np.ndarray
    state: np.ndarray
    field: np.ndarray
    truncation: float


def _seen_faces(vertices, faces, grid, W):
    """Faces in cells whose eight corners all have weight."""
    centroid = vertices[faces].mean(axis=1)
    cell = np.floor((centroid - grid.origin) / grid.spacing).astype(np.int64)
    cell = np.clip(cell, 0, np.array(grid.shape) - 2)
    seen = W > 0
    keep = np.ones(len(faces), dtype=bool)
    for corner in np.ndindex(2, 2, 2):
        c = cell + corner
        keep &= seen[c[:, 0], c[:, 1], c[:, 2]]
    return keep


def merge(range_images, resolution=256, carve=True, fill_holes=True, *,
          grid=None, truncation=None, carve_free=CONSISTENT, close=3,
          margin=0.05, return_volumes=False, **depth_map_options):
    """Merge range images into one mesh (Curless and Levoy, 1996).

    1. :func:`depth_map` of every scan; 2. the cumulative signed distance
    and weight (:func:`integrate`) and, with ``carve``, the voxel states
    (:func:`carve`) in the same pass; 3. the extraction field
    (:func:`extraction_field`), cleaned to one solid (:func:`clean_solid`)
    when filling holes; 4. its zero set by
    :func:`surfrec_edu.scans.marching_cubes.isosurface`. Without hole filling,
    only triangles in cells whose eight corners all have weight are kept: the
    surface the scans saw, with holes where they saw nothing.

    Parameters
    ----------
    range_images : sequence of RangeImage (or DepthMap)
        Orthographic range images in one world frame, for example
        ``datasets.load_bunny_scans(aligned=True)``.
    resolution : int, optional
        Voxels along the longest side of the grid (ignored if ``grid`` is
        given).
    carve : bool, optional
        Label empty space. Without it every voxel without weight is unseen.
    fill_holes : bool, optional
        Close the surface with the boundary between unseen and empty space.
        Needs ``carve`` (without carving nothing is empty, so the fill would
        wrap the whole grid).
    grid : Grid, optional
        By default ``Grid.fit`` of every scanned point with ``margin``.
    truncation : float, optional
        Half-width of the band; 4 voxels by default.
    carve_free : bool, "consistent" or sequence of them, optional
        See :func:`carve`. The default checks each empty pixel against the
        other scans, which merges the ten bunny scans into one closed
        genus-0 surface (trusting every empty pixel cuts tunnels).
    close : int, optional
        See :func:`extraction_field` (used only when filling holes).
    margin : float, optional
        See :meth:`Grid.fit`.
    return_volumes : bool, optional
        Return a :class:`Merge` with the volumes instead of the mesh alone.
    **depth_map_options
        Passed to :func:`depth_map`.

    Returns
    -------
    vertices : ndarray of float64, shape (n, 3)
    faces : ndarray of int64, shape (m, 3)
        Outward oriented (normals toward empty space).

    Raises
    ------
    TypeError, ValueError
        For bad range images, a bad grid or resolution, a grid that
        contains none of the scanned points, or ``fill_holes`` without
        ``carve``.

    Examples
    --------
    >>> scans = datasets.load_bunny_scans()           # doctest: +SKIP
    >>> vertices, faces = merge(scans, resolution=128)  # doctest: +SKIP
    """
    if fill_holes and not carve:
        raise ValueError("fill_holes needs carve=True: without carving no "
                         "voxel is known to be empty, and the fill would "
                         "wrap the whole grid")
    maps = _as_depth_maps(range_images, depth_map_options)
    grid = _merge_grid(maps, grid, resolution, margin)
    truncation = _truncation(truncation, grid)
    # 1-2. Cumulative distance and weight; the voxels seen to be empty.
    D, W, empty = accumulate(maps, grid, truncation, carve=carve,
                             carve_free=carve_free)
    if empty is None:
        empty = np.zeros(grid.shape, dtype=bool)
    state = _states(W, empty)
    # 3. The field whose zero set is the surface (holes filled: one solid).
    field = extraction_field(D, W, state, truncation,
                             close=close if fill_holes else 0)
    if fill_holes:
        field = clean_solid(_outside_border(field, truncation))
    # 4. Its zero set.
    vertices, faces = isosurface(field, 0.0, spacing=grid.spacing,
                                 origin=grid.origin)
    if not fill_holes and len(faces):
        # Only what the scans saw: cells whose eight corners have weight.
        vertices, faces = _keep_faces(vertices, faces,
                                      _seen_faces(vertices, faces, grid, W))
    if return_volumes:
        return Merge(vertices, faces, grid, D, W, state, field, truncation)
    return vertices, faces


def _merge_grid(maps, grid, resolution, margin):
    """The given grid, or one fitted to the scanned points; it must hold some."""
    points = np.concatenate([_map_points(dm) for dm in maps])
    if grid is None:
        grid = Grid.fit(points, resolution, margin=margin)
    grid = _check_grid(grid)
    upper = grid.origin + grid.spacing * (np.array(grid.shape) - 1)
    inside = (points >= grid.origin) & (points <= upper)
    if not inside.all(axis=1).any():
        raise ValueError(f"the grid (from {grid.origin} to {upper}) contains "
                         f"none of the {len(points)} scanned points")
    return grid


def _outside_border(field, truncation):
    """The object lies inside the grid: its outermost layer is outside."""
    for axis in range(3):
        index = [slice(None)] * 3
        index[axis] = [0, -1]
        index = tuple(index)
        field[index] = np.maximum(field[index], np.float32(truncation))
    return field


def _keep_faces(vertices, faces, keep):
    """The kept faces and the vertices they use, renumbered."""
    faces = faces[keep]
    used = np.unique(faces)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return vertices[used], remap[faces]


def _map_points(dm):
    """The world points of a depth map's covered pixels."""
    v, u = np.nonzero(np.isfinite(dm.depth))
    r = np.column_stack([dm.offset[0] + dm.pixel * u, dm.offset[1] + dm.pixel * v, dm.depth[v, u]])
    return r @ dm.rotation
