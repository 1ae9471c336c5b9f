"""A simulated range scanner: range images of known shapes, with noise and dropouts.

Real scans teach what scanners do; simulated scans of shapes whose every
point and normal is known teach how far an algorithm can be trusted.
:func:`simulate_range_scan` is an orthographic scanner like the Stanford
Cyberware scans (chapter 10): a grid of parallel lines of sight along -z of
its own frame, the scanner on the +z side. It scans either an analytic
surface of :mod:`surfrec_edu.datasets` (by sphere tracing its implicit
function along all rays at once) or a triangle mesh (by a vectorised
z-buffer, which for parallel rays is exact ray-triangle intersection), and
can add what real scanners add: Gaussian range noise along the line of
sight, random dropouts, and the loss of surface seen at grazing angles.

References
----------
.. [1] J. C. Hart, "Sphere tracing: a geometric method for the antialiased
   ray tracing of implicit surfaces", The Visual Computer 12, 1996.
.. [2] G. Turk and M. Levoy, "Zippered polygon meshes from range images",
   SIGGRAPH 1994.
"""

import numpy as np

from .._validation import as_faces, as_number, as_points, as_positive
from ._frames import check_pose, check_vector
from .range_images import RangeImage

__all__ = ["simulate_range_scan", "scan_grid", "trace_implicit", "rasterize_mesh",
           "rasterize_chunk", "MAX_CELLS"]

#: Grid margin: the default pixel size leaves this fraction of the surface's
#: extent empty on each side, so the silhouette lies inside the image.
_MARGIN = 0.04

#: Sphere tracing: the smallest and largest step, as fractions of the
#: surface's scale (the diagonal of its bounding box). The largest step bounds
#: how thin a part of the surface may be and still be hit (1 % of the scale).
_MIN_STEP = 1e-4
_MAX_STEP = 1e-2
_MAX_MARCH = 4000
_BISECTIONS = 60

#: The largest scan grid, in cells: its points alone take 24 bytes a cell,
#: so this (2.4 GB) refuses a mistyped shape before NumPy tries to allocate it.
MAX_CELLS = 100_000_000


def _is_surface(obj):
    return hasattr(obj, "implicit") and hasattr(obj, "bounds") and hasattr(obj, "normal")


def _as_mesh(surface):
    if isinstance(surface, tuple) and len(surface) == 2:
        vertices, faces = surface
    elif hasattr(surface, "vertices") and hasattr(surface, "faces"):
        vertices, faces = surface.vertices, surface.faces
    else:
        raise TypeError(
            "surface must be an analytic surface of surfrec_edu.datasets (sphere, ellipsoid, torus, "
            f"double_torus) or a mesh (vertices, faces), got {type(surface).__name__}"
        )
    vertices = as_points(vertices, dim=3, min_points=3, name="vertices")
    faces = as_faces(faces, n_vertices=len(vertices))
    if len(faces) == 0:
        raise ValueError("the mesh has no faces")
    return vertices, faces


def scan_grid(extent_points, *, shape=(200, 200), pixel_size=None):
    """The pixel centres of a scan grid fitted around points of the scan frame.

    Cell ``(r, c)`` looks along -z through ``x = x0 + c * pixel_size``,
    ``y = y0 + r * pixel_size`` (columns along +x, rows along +y, as in the
    Stanford scans), the grid centred on the points' x-y bounding box.

    Parameters
    ----------
    extent_points : array_like, shape (n, 3)
        Points in the scan frame whose projection the grid must cover
        (corners of a bounding box, or a mesh's vertices).
    shape : tuple of 2 int, optional
        ``(H, W)``, rows and columns.
    pixel_size : float, optional
        The spacing of the lines of sight; by default the smallest spacing
        whose grid covers the projection with a margin of 4 % on each side.

    Returns
    -------
    x : ndarray, shape (W,)
        The x coordinate of each column.
    y : ndarray, shape (H,)
        The y coordinate of each row.

    Raises
    ------
    ValueError
        If ``shape`` is not two integers >= 2 (at most ``MAX_CELLS`` cells),
        or ``pixel_size`` is not positive or too small to tell neighbouring
        pixels apart in float64.
    """
    extent_points = as_points(extent_points, dim=3, name="extent_points")
    rows, cols = _check_shape(shape)
    low, high = extent_points[:, :2].min(axis=0), extent_points[:, :2].max(axis=0)
    centre, size = (low + high) / 2, high - low
    if pixel_size is None:
        size = size * (1 + 2 * _MARGIN)
        pixel_size = max(size[0] / (cols - 1), size[1] / (rows - 1))
        if pixel_size == 0:
            raise ValueError("the surface projects to a single point; give pixel_size")
    pixel_size = as_positive(pixel_size, "pixel_size")
    x = centre[0] + (np.arange(cols) - (cols - 1) / 2) * pixel_size
    y = centre[1] + (np.arange(rows) - (rows - 1) / 2) * pixel_size
    if not ((np.diff(x) > 0).all() and (np.diff(y) > 0).all()):
        raise ValueError(f"pixel_size {pixel_size:.3g} is too small to separate the pixels at "
                         f"coordinates of size {np.abs(centre).max():.3g}")
    return x, y


def _check_shape(shape):
    """``(H, W)`` as two Python ints, each at least 2, at most MAX_CELLS cells."""
    values = np.atleast_1d(np.asarray(shape, dtype=object)).ravel()
    integral = [isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))
                for v in values]
    if len(values) != 2 or not all(integral) or min(values) < 2:
        raise ValueError(f"shape must be two integers (H, W), each at least 2, got {shape!r}")
    rows, cols = int(values[0]), int(values[1])
    if rows * cols > MAX_CELLS:
        raise ValueError(f"shape {rows} x {cols} has {rows * cols:.3g} cells, more than "
                         f"MAX_CELLS = {MAX_CELLS:.3g}; scan with a smaller grid")
    return rows, cols


def _box_corners(bounds):
    low, high = np.asarray(bounds, dtype=np.float64)
    return np.array([[(low, high)[i][0], (low, high)[j][1], (low, high)[k][2]]
                     for i in (0, 1) for j in (0, 1) for k in (0, 1)])


def trace_implicit(surface, origins, direction):
    """First hits of rays with an implicit surface, by sphere tracing.

    All rays march at once. Each step advances by 0.9 times the surface's
    first-order distance estimate ``|f| / |grad f|``, clamped between
    ``1e-4`` and ``1e-2`` times the surface's scale; the first step that
    ends inside (``f <= 0``) brackets the hit, which bisection then pins
    down to rounding error. The clamp keeps the march safe where the
    estimate overshoots (far from the surface, or inside its concavities)
    and bounds its length near grazing rays; a part of the surface thinner
    than 1 % of the scale may be missed.

    Parameters
    ----------
    surface : datasets.Surface
        Anything with ``implicit`` (negative inside), ``distance_estimate``
        and ``bounds``.
    origins : array_like, shape (n, 3)
        Ray origins, outside the surface.
    direction : array_like, shape (3,)
        The common unit direction of the rays.

    Returns
    -------
    hits : ndarray of float64, shape (n, 3)
        The first point of the surface on each ray; NaN where the ray
        misses.

    Raises
    ------
    TypeError, ValueError
        If ``origins`` is not ``(n, 3)`` finite numbers or ``direction`` is
        not three finite numbers, not all zero.
    """
    origins = as_points(origins, dim=3, min_points=0, name="origins")
    direction = check_vector(direction, "direction")
    length = np.linalg.norm(direction)
    if not length > 0:
        raise ValueError("direction must not be the zero vector")
    direction = direction / length
    low, high = np.asarray(surface.bounds, dtype=np.float64)
    scale = float(np.linalg.norm(high - low))
    pad = 0.01 * scale
    low, high = low - pad, high + pad
    # slab test against the padded box: where each ray enters and leaves it
    # A component below 1e-12 moves the ray by less than 1e-12 of its length
    # along that axis: parallel to the slab (1 / 1e-310 would overflow).
    flat = np.abs(direction) < 1e-12
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        inverse = 1.0 / np.where(flat, 1.0, direction)
        t0 = (low - origins) * inverse
        t1 = (high - origins) * inverse
    inside_slab = (origins >= low) & (origins <= high)
    t0 = np.where(flat, np.where(inside_slab, -np.inf, np.inf), t0)
    t1 = np.where(flat, np.where(inside_slab, np.inf, -np.inf), t1)
    t_enter = np.maximum(np.minimum(t0, t1).max(axis=1), 0.0)
    t_leave = np.maximum(t0, t1).min(axis=1)

    n = len(origins)
    t = t_enter.copy()
    hit_low = np.full(n, np.nan)
    hit_high = np.full(n, np.nan)
    active = np.flatnonzero(t_enter < t_leave)
    for _ in range(_MAX_MARCH):
        if active.size == 0:
            break
        p = origins[active] + t[active, None] * direction
        step = np.clip(0.9 * surface.distance_estimate(p), _MIN_STEP * scale, _MAX_STEP * scale)
        t_next = t[active] + step
        inside = surface.implicit(origins[active] + t_next[:, None] * direction) <= 0
        hit = active[inside]
        hit_low[hit], hit_high[hit] = t[hit], t_next[inside]
        t[active] = t_next
        active = active[~inside & (t_next < t_leave[active])]
    found = np.flatnonzero(np.isfinite(hit_low))
    a, b = hit_low[found], hit_high[found]
    o = origins[found]
    for _ in range(_BISECTIONS):
        middle = 0.5 * (a + b)
        inside = surface.implicit(o + middle[:, None] * direction) <= 0
        b = np.where(inside, middle, b)
        a = np.where(inside, a, middle)
    hits = np.full((n, 3), np.nan)
    hits[found] = o + (0.5 * (a + b))[:, None] * direction
    return hits


def rasterize_mesh(vertices, faces, x, y):
    """The nearest surface seen along -z through each grid cell: a z-buffer.

    For lines of sight parallel to z, the intersection of the line through
    ``(x_c, y_r)`` with a triangle is found in the triangle's projection:
    if the barycentric coordinates of ``(x_c, y_r)`` in the projected
    triangle are all non-negative, the line meets the triangle at the same
    barycentric combination of its corners' z. Each triangle is tested only
    against the cells in its projected bounding box, and each cell keeps its
    largest z (the hit nearest a scanner on the +z side).

    Parameters
    ----------
    vertices : ndarray, shape (n, 3)
        In the scan frame.
    faces : ndarray of int, shape (m, 3)
    x : ndarray, shape (W,)
        Evenly spaced, increasing column coordinates.
    y : ndarray, shape (H,)
        Evenly spaced, increasing row coordinates.

    Returns
    -------
    depth : ndarray of float64, shape (H, W)
        z of the visible surface; NaN where the line misses the mesh.
    face : ndarray of int64, shape (H, W)
        The triangle seen in each cell; -1 where none.

    Raises
    ------
    TypeError, ValueError
        If the mesh is not finite ``(n, 3)`` vertices with faces indexing
        them, or ``x`` or ``y`` is not a non-empty, finite, increasing 1-D
        array.
    """
    vertices = as_points(vertices, dim=3, name="vertices")
    faces = as_faces(faces, n_vertices=len(vertices))
    x, y = _check_axis(x, "x"), _check_axis(y, "y")
    if len(x) * len(y) > MAX_CELLS:
        raise ValueError(f"the grid has {len(x) * len(y):.3g} cells, more than "
                         f"MAX_CELLS = {MAX_CELLS:.3g}")
    rows, cols = len(y), len(x)
    dx = x[1] - x[0] if cols > 1 else 1.0
    dy = y[1] - y[0] if rows > 1 else 1.0
    tri = vertices[faces]                                   # (m, 3, 3)
    # the cells whose centres lie in each triangle's bounding box
    low, high = tri[:, :, :2].min(axis=1), tri[:, :, :2].max(axis=1)
    with np.errstate(over="ignore"):    # far off a fine grid: inf, clipped
        c0 = np.ceil((low[:, 0] - x[0]) / dx - 1e-9).clip(0, cols)
        c1 = np.floor((high[:, 0] - x[0]) / dx + 1e-9).clip(-1, cols - 1)
        r0 = np.ceil((low[:, 1] - y[0]) / dy - 1e-9).clip(0, rows)
        r1 = np.floor((high[:, 1] - y[0]) / dy + 1e-9).clip(-1, rows - 1)
    box = np.stack([c0, c1, r0, r1], axis=1).astype(np.int64)
    n_cols = np.maximum(box[:, 1] - box[:, 0] + 1, 0)
    n_rows = np.maximum(box[:, 3] - box[:, 2] + 1, 0)
    counts = n_cols * n_rows
    todo = np.flatnonzero(counts > 0)

    depth = np.full(rows * cols, -np.inf)
    seen = np.full(rows * cols, -1, dtype=np.int64)
    start = 0
    while start < len(todo):        # chunks of about _CHUNK candidates
        total = np.cumsum(counts[todo[start:]])
        stop = start + max(1, int(np.searchsorted(total, _CHUNK)))
        rasterize_chunk(tri, box, todo[start:stop], counts, x, y,
                         depth, seen)
        start = stop
    depth = np.where(np.isfinite(depth), depth, np.nan)
    return depth.reshape(rows, cols), seen.reshape(rows, cols)


def _check_axis(values, name):
    if isinstance(values, (str, bytes)) or np.ndim(values) != 1:
        raise ValueError(f"{name} must be a 1-D array of coordinates, got shape {np.shape(values)}")
    values = as_points(np.reshape(values, (-1, 1)), dim=1, name=name)[:, 0]
    if len(values) > 1 and not (np.diff(values) > 0).all():
        raise ValueError(f"{name} must be increasing")
    return values


#: Candidate (triangle, cell) pairs per chunk of :func:`rasterize_mesh`.
_CHUNK = 2_000_000


def rasterize_chunk(tri, box, which, counts, x, y, depth, seen):
    """Test the cells of some triangles' boxes; keep the nearest hits."""
    cols = len(x)
    m = counts[which]
    pair = np.repeat(which, m)                     # one row per candidate
    local = np.arange(m.sum()) - np.repeat(np.cumsum(m) - m, m)
    width = box[pair, 1] - box[pair, 0] + 1
    cc = box[pair, 0] + local % width
    rr = box[pair, 2] + local // width
    px, py = x[cc], y[rr]
    a, b, c = tri[pair, 0], tri[pair, 1], tri[pair, 2]

    def edge(p, q):            # twice the signed area of (p, q, the cell)
        ux, uy = q[:, 0] - p[:, 0], q[:, 1] - p[:, 1]
        return ux * (py - p[:, 1]) - uy * (px - p[:, 0])

    area = edge(a, b) + edge(b, c) + edge(c, a)    # twice the projected area
    with np.errstate(invalid="ignore", divide="ignore"):
        wa, wb, wc = edge(b, c) / area, edge(c, a) / area, edge(a, b) / area
    inside = (wa >= -1e-12) & (wb >= -1e-12) & (wc >= -1e-12) & (area != 0)
    # only inside: an edge-on triangle (area 0) has infinite weights
    wa, wb, wc = wa[inside], wb[inside], wc[inside]
    z = wa * a[inside, 2] + wb * b[inside, 2] + wc * c[inside, 2]
    cell, pair = (rr * cols + cc)[inside], pair[inside]
    if cell.size == 0:         # no cell centre inside any of these triangles
        return
    # per cell, the largest z: sort by (cell, z), keep each cell's last
    order = np.lexsort((z, cell))
    cell, z, pair = cell[order], z[order], pair[order]
    last = np.r_[cell[1:] != cell[:-1], True]
    cell, z, pair = cell[last], z[last], pair[last]
    nearer = z > depth[cell]
    depth[cell[nearer]] = z[nearer]
    seen[cell[nearer]] = pair[nearer]


def simulate_range_scan(surface, *, pose=None, shape=(200, 200), pixel_size=None, noise=0.0,
                        dropout=0.0, seed=0, max_angle=None, name="simulated"):
    """A simulated orthographic range scan of an analytic surface or a mesh.

    The scanner sits on the +z side of its own frame and looks along -z:
    cell ``(r, c)`` is the first point of the surface on the line through
    ``(x0 + c * pixel_size, y0 + r * pixel_size)`` parallel to -z. ``pose``
    places the scan frame in the world, where the surface lives. Then, in
    this order: cells where the surface is seen at more than ``max_angle``
    from face-on are emptied (grazing angle), each cell is emptied with
    probability ``dropout``, and Gaussian noise of standard deviation
    ``noise`` moves each point along its line of sight.

    Parameters
    ----------
    surface : datasets.Surface or tuple
        An analytic surface of :mod:`surfrec_edu.datasets` (``sphere()``,
        ``ellipsoid()``, ``torus()``, ``double_torus()``), traced with
        :func:`trace_implicit`; or a mesh ``(vertices, faces)`` (or an object
        with ``vertices`` and ``faces``), in the world frame, rasterised with
        :func:`rasterize_mesh`.
    pose : array_like, shape (4, 4), optional
        Scan-to-world rigid motion; the identity by default (looking down
        the world's -z axis).
    shape : tuple of 2 int, optional
        ``(H, W)``.
    pixel_size : float, optional
        Spacing of the lines of sight; by default fitted so that the grid
        covers the surface's bounding box (seen from the scanner) with a 4 %
        margin.
    noise : float, optional
        Standard deviation of the range noise, in the units of the surface.
    dropout : float, optional
        Fraction of cells lost at random, in ``[0, 1)``.
    seed : int or numpy.random.Generator, optional
    max_angle : float, optional
        In radians, in ``(0, pi/2]``: cells whose surface normal makes a
        larger angle with the reversed line of sight are lost. None keeps
        every visible cell.
    name : str, optional

    Returns
    -------
    RangeImage
        ``points`` ``(H, W, 3)`` in the scan frame (NaN where nothing was
        seen), ``pose`` as given, ``view_direction`` ``(0, 0, -1)``.

    Raises
    ------
    TypeError
        If ``surface`` is neither an analytic surface nor a mesh.
    ValueError
        If ``pose`` is not a rigid motion, ``shape`` or ``pixel_size`` is
        invalid, ``noise`` is negative, ``dropout`` is outside ``[0, 1)``,
        ``max_angle`` is outside ``(0, pi/2]``, or the scanner sees nothing.

    Examples
    --------
    >>> from surfrec_edu import datasets
    >>> scan = simulate_range_scan(datasets.sphere(), shape=(40, 40))
    >>> scan.shape, bool(np.allclose(np.linalg.norm(scan.valid_points(), axis=1), 1.0))
    ((40, 40), True)
    >>> bool((scan.valid_points()[:, 2] >= 0).all())  # only the upper half is visible
    True
    """
    pose = np.eye(4) if pose is None else check_pose(pose)
    noise = as_number(noise, "noise", low=0)
    dropout = as_number(dropout, "dropout", low=0, high=1, high_open=True)
    if max_angle is not None:
        max_angle = float(max_angle)
        if not 0 < max_angle <= np.pi / 2:
            raise ValueError(f"max_angle must lie in (0, pi/2] radians, got {max_angle}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    rotation, translation = pose[:3, :3], pose[:3, 3]

    if _is_surface(surface):
        corners = (_box_corners(surface.bounds) - translation) @ rotation  # world -> scan
        x, y = scan_grid(corners, shape=shape, pixel_size=pixel_size)
        top = corners[:, 2].max() + 0.05 * (np.ptp(corners[:, 2]) + 1e-12)
        gx, gy = np.meshgrid(x, y)
        origins = np.stack([gx, gy, np.full_like(gx, top)], axis=-1).reshape(-1, 3)
        origins_world = origins @ rotation.T + translation
        direction_world = rotation @ np.array([0.0, 0.0, -1.0])
        hits_world = trace_implicit(surface, origins_world, direction_world)
        hit = np.isfinite(hits_world[:, 0])
        normals_world = np.full_like(hits_world, np.nan)
        normals_world[hit] = surface.normal(hits_world[hit])
        points = (hits_world - translation) @ rotation
        normals = normals_world @ rotation
    else:
        vertices, faces = _as_mesh(surface)
        local = (vertices - translation) @ rotation
        x, y = scan_grid(local[np.unique(faces)], shape=shape, pixel_size=pixel_size)
        depth, face = rasterize_mesh(local, faces, x, y)
        gx, gy = np.meshgrid(x, y)
        points = np.stack([gx, gy, depth], axis=-1).reshape(-1, 3)
        a, b, c = (local[faces[:, j]] for j in range(3))
        face_normal = np.cross(b - a, c - a)
        face_normal /= np.maximum(np.linalg.norm(face_normal, axis=1, keepdims=True), 1e-300)
        normals = np.full_like(points, np.nan)
        seen = face.ravel() >= 0
        normals[seen] = face_normal[face.ravel()[seen]]

    valid = np.isfinite(points[:, 2])
    if max_angle is not None:
        with np.errstate(invalid="ignore"):
            facing = np.abs(normals[:, 2])  # cosine with the line of sight (0, 0, -1)
        valid &= facing >= np.cos(max_angle) - 1e-12
    if dropout > 0:
        valid &= rng.random(len(points)) >= dropout
    if noise > 0:
        points[:, 2] -= noise * rng.standard_normal(len(points))  # along the line of sight
    points[~valid] = np.nan
    if not valid.any():
        raise ValueError("the simulated scanner sees nothing: check pose, pixel_size and the surface")
    rows, cols = len(y), len(x)
    return RangeImage(points.reshape(rows, cols, 3), pose=pose, view_direction=(0.0, 0.0, -1.0), name=name)
