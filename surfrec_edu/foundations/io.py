"""Reading and writing point sets and triangle meshes.

Four file formats, chosen by the file name's suffix (case does not matter):

=========================  ==================  ==========================
suffix                     points              mesh
=========================  ==================  ==========================
``.ply``                   ``vertex`` x y z    ``vertex`` + ``face``
                           (nx ny nz)          (ASCII or binary)
``.obj``                   ``v`` lines         ``v`` + ``f`` lines
``.xyz``, ``.pts``,        ``x y z [nx ny     (no faces)
``.txt``                   nz]`` per line
=========================  ==================  ==========================

PLY files are read with :mod:`plyfile` [1]_; the text body of an ASCII PLY
file, which ``plyfile`` reads one value at a time, is parsed with NumPy after
``plyfile`` has read the header (the Stanford range scans are ASCII PLY of
40,000 points and 200,000 grid cells each). Polygons (PLY faces and OBJ
``f`` lines with more than three corners) are split into triangle fans.

Everything read is checked like any other input of the package: a file with
NaN coordinates, no vertices, face indices out of range or faces with fewer
than three corners raises a ``ValueError`` naming the file and the problem.
Writing is atomic: the data goes to a temporary file in the target's folder,
which then replaces the target in one step (:func:`os.replace`), so a reader
never sees half a file and an interrupted write leaves the old file intact.

References
----------
.. [1] D. Dlaska, plyfile: NumPy-based PLY format input and output for
   Python, https://github.com/dranjan/python-plyfile
.. [2] P. Bourke, "PLY - Polygon File Format",
   http://paulbourke.net/dataformats/ply/
"""

import itertools
import os
import secrets
import warnings
from pathlib import Path

import numpy as np

from .._validation import _as_index_array, as_points

__all__ = [
    "POINT_SUFFIXES",
    "MESH_SUFFIXES",
    "read_points",
    "read_mesh",
    "write_points",
    "write_mesh",
    "read_ply_elements",
    "ply_vertex_arrays",
]

#: Suffixes :func:`read_points` and :func:`write_points` understand.
POINT_SUFFIXES = (".ply", ".obj", ".xyz", ".pts", ".txt")
#: Suffixes :func:`read_mesh` and :func:`write_mesh` understand.
MESH_SUFFIXES = (".ply", ".obj")

_XYZ_SUFFIXES = (".xyz", ".pts", ".txt")
_FACE_PROPERTY_NAMES = ("vertex_indices", "vertex_index")


# ---------------------------------------------------------------------------
# small helpers


def _suffix(path, allowed, what):
    suffix = Path(path).suffix.lower()
    if suffix not in allowed:
        raise ValueError(
            f"{os.fspath(path)}: unknown {what} file type {suffix or '(no suffix)'!r}; "
            f"use one of {', '.join(allowed)}"
        )
    return suffix


def _existing_file(path):
    path = Path(os.fspath(path))
    if not path.exists():
        raise FileNotFoundError(f"{path}: no such file")
    if path.is_dir():
        raise IsADirectoryError(f"{path}: is a folder, not a file")
    if path.stat().st_size == 0:
        raise ValueError(f"{path}: the file is empty")
    return path


def _checked_points(values, path, what="vertices"):
    """``as_points`` with the file named in the error message."""
    try:
        return as_points(values, dim=3, name=what)
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from None


def _checked_faces(faces, n_vertices, path):
    """Triangles as indices in range; a triangle may repeat a vertex, as
    scikit-image's marching cubes and Open3D write them (the mesh functions
    ignore those for topology)."""
    try:
        return _as_index_array(faces, 3, "faces", n_vertices)
    except ValueError as error:
        raise ValueError(f"{path}: {error}") from None


class _Lists:
    """A list property of ``count`` rows: row lengths and all values, flat."""

    __slots__ = ("lengths", "values")

    def __init__(self, lengths, values):
        self.lengths = np.asarray(lengths, dtype=np.int64)
        self.values = np.asarray(values)

    @classmethod
    def from_objects(cls, column):
        """From plyfile's object array of per-row arrays (or a 2D array)."""
        column = np.array(column)  # a copy: the input may be a memory map of the file
        if column.dtype != object:  # fixed-length lists, read as a 2D array
            column = column.reshape(len(column), -1)
            return cls(np.full(len(column), column.shape[1]), column.ravel())
        lengths = np.fromiter((len(row) for row in column), dtype=np.int64, count=len(column))
        values = np.concatenate(list(column)) if lengths.sum() else np.zeros(0, dtype=np.int64)
        return cls(lengths, values)

    def __len__(self):
        return len(self.lengths)


def _fan_triangulate(lists, path):
    """Triangles ``(v0, vi, vi+1)`` of every polygon; ValueError if one has < 3 corners."""
    lengths = lists.lengths
    if len(lengths) and lengths.min() < 3:
        row = int(np.flatnonzero(lengths < 3)[0])
        raise ValueError(
            f"{path}: the face list is not a list of triangles or polygons: "
            f"face {row} has {int(lengths[row])} corner(s), at least 3 are needed"
        )
    values = lists.values.astype(np.int64, copy=False)
    if len(lengths) and np.all(lengths == 3):
        return values.reshape(-1, 3)
    starts = np.cumsum(lengths) - lengths
    fans = lengths - 2
    polygon = np.repeat(np.arange(len(lengths)), fans)
    k = np.arange(fans.sum()) - np.repeat(np.cumsum(fans) - fans, fans)
    first = starts[polygon]
    return np.stack([values[first], values[first + 1 + k], values[first + 2 + k]], axis=1)


def _write_atomically(path, write):
    """Call ``write(binary_file)`` on a temporary file, then move it to ``path``."""
    path = Path(os.fspath(path))
    folder = path.parent
    if not folder.is_dir():
        raise FileNotFoundError(f"{path}: the folder {folder} does not exist")
    temporary = folder / f".{path.name}.{secrets.token_hex(4)}.tmp"
    # os.open applies the umask, so the file gets the usual permissions
    # (tempfile.mkstemp would make it private to the user).
    descriptor = os.open(temporary, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(descriptor, "wb") as stream:
            write(stream)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


# ---------------------------------------------------------------------------
# PLY


def _plyfile():
    try:
        import plyfile
    except ImportError:  # pragma: no cover - plyfile is a pinned requirement
        raise ImportError("reading and writing PLY files needs plyfile: pip install plyfile") from None
    return plyfile


def _ply_error(path, error):
    return ValueError(f"{path}: not a valid PLY file ({error})")


def read_ply_elements(path):
    """Read a PLY file into ``(header, elements)``.

    ``header`` is the :class:`plyfile.PlyData` (its ``obj_info`` and
    ``comments``, and the elements' names, counts and properties);
    ``elements`` maps element name -> {property name -> ndarray (scalar
    property) or :class:`_Lists` (list property)}.
    """
    plyfile = _plyfile()

    path = _existing_file(path)
    with open(path, "rb") as stream:
        if stream.read(3) != b"ply":
            raise ValueError(f"{path}: not a PLY file (it does not start with 'ply')")
        stream.seek(0)
        parse_header = getattr(plyfile.PlyData, "_parse_header", None)
        try:
            header = parse_header(stream) if parse_header is not None else None
        except (plyfile.PlyParseError, ValueError) as error:  # ValueError: a repeated element
            raise _ply_error(path, error) from None
        if header is not None:
            _check_element_counts(path, header, os.fstat(stream.fileno()).st_size - stream.tell())
        if header is not None and header.text:
            body = stream.read()
            try:
                return header, _parse_ascii_body(header, body)
            except _NotFast:
                pass  # unusual layout or malformed text: let plyfile read (and report) it
    try:
        with warnings.catch_warnings():
            # plyfile warns "loadtxt: input contained no data" for empty lists
            warnings.simplefilter("ignore", UserWarning)
            data = _plyfile_read(path)
    except plyfile.PlyParseError as error:
        raise _ply_error(path, error) from None
    except (ValueError, TypeError, UnicodeDecodeError) as error:
        raise _ply_error(path, error) from None
    elements = {}
    for element in data.elements:
        columns = {}
        for prop in element.properties:
            column = element.data[prop.name]
            if isinstance(prop, plyfile.PlyListProperty):
                columns[prop.name] = _Lists.from_objects(column)
            else:
                columns[prop.name] = np.array(column)  # a copy, not a memory map
        elements[element.name] = columns
    return data, elements


def _check_element_counts(path, header, body_bytes):
    """Refuse a header whose element counts the rest of the file cannot hold.

    Each row of an element takes at least a known number of bytes: in a
    binary file the sizes of its scalar properties and of each list's
    length; in an ASCII file two characters (a digit and a separator) per
    property. A header claiming more rows than the body can hold is
    truncated or corrupt, and reading it would first allocate memory for
    every claimed row (terabytes for a count of 10**13): fail now instead.
    """
    plyfile = _plyfile()

    needed = 0
    for element in header.elements:
        if element.count < 0:
            raise ValueError(f"{path}: not a valid PLY file (the header gives element "
                             f"{element.name!r} a negative count, {element.count})")
        if header.text:
            row = 2 * len(element.properties)
        else:
            row = 0
            for prop in element.properties:
                if isinstance(prop, plyfile.PlyListProperty):
                    row += np.dtype(prop.list_dtype()[0]).itemsize
                else:
                    row += np.dtype(prop.dtype()).itemsize
        needed += element.count * row
        if needed > body_bytes:
            raise ValueError(
                f"{path}: not a valid PLY file (the header declares {element.count} "
                f"{element.name!r} rows, which need at least {needed} bytes, but only "
                f"{body_bytes} bytes follow the header: truncated, or a corrupt header)"
            )


def _plyfile_read(path):
    """plyfile's reader; fixed-length (triangle) face lists memory-mapped when possible."""
    plyfile = _plyfile()

    try:
        return plyfile.PlyData.read(str(path), known_list_len={"face": {n: 3 for n in _FACE_PROPERTY_NAMES}})
    except plyfile.PlyElementParseError as error:
        if "unexpected list length" not in str(error):
            raise
    return plyfile.PlyData.read(str(path))


class _NotFast(Exception):
    """The fast ASCII parser does not handle this file; use plyfile's."""


def _parse_ascii_body(header, body):
    """Parse the body of an ASCII PLY file with NumPy (one element row per line).

    All numbers are parsed at once (``np.fromstring``); the number of tokens
    on each line, found from the bytes, checks that every row has the
    values its element declares and locates the list lengths.
    """
    plyfile = _plyfile()

    if not body.endswith(b"\n"):
        body += b"\n"
    try:
        text = body.decode("ascii")
        numbers = np.fromstring(text, sep=" ")
    except (UnicodeDecodeError, ValueError):  # not text, or a token that is not a number
        raise _NotFast from None
    chars = np.frombuffer(body, dtype=np.uint8)
    space = (chars == 32) | (chars == 9) | (chars == 13) | (chars == 10)
    token_start = ~space
    token_start[1:] &= space[:-1]
    line_end = np.flatnonzero(chars == 10)
    tokens_before_line_end = np.searchsorted(np.flatnonzero(token_start), line_end)
    tokens_per_line = np.diff(tokens_before_line_end, prepend=0)
    if numbers.size != tokens_per_line.sum():
        raise _NotFast
    first_token = np.concatenate([[0], np.cumsum(tokens_per_line)])

    elements = {}
    line = 0
    for element in header.elements:
        rows = slice(line, line + element.count)
        line += element.count
        if line > len(tokens_per_line):
            raise _NotFast  # early end of file: plyfile says so
        counts = tokens_per_line[rows]
        offset = first_token[rows.start]
        values = numbers[offset:first_token[rows.stop]]
        props = element.properties
        is_list = [isinstance(p, plyfile.PlyListProperty) for p in props]
        if not any(is_list):
            if np.any(counts != len(props)):
                raise _NotFast
            table = values.reshape(element.count, len(props))
            elements[element.name] = {
                p.name: table[:, i].astype(p.dtype()) for i, p in enumerate(props)
            }
        elif len(props) == 1:  # a single list per row, e.g. faces or range grid cells
            prop = props[0]
            starts = first_token[rows] - offset
            if np.any(counts == 0) or np.any(values[starts] != counts - 1):
                raise _NotFast
            keep = np.ones(len(values), dtype=bool)
            keep[starts] = False
            items = values[keep]
            if np.dtype(prop.val_dtype).kind in "iu" and np.any(items != np.round(items)):
                raise _NotFast
            elements[element.name] = {
                prop.name: _Lists(counts - 1, items.astype(prop.val_dtype))
            }
        else:
            raise _NotFast
    return elements


def ply_vertex_arrays(path, elements, *, normals=False):
    """The vertex positions (and normals) of PLY ``elements``, checked.

    Parameters
    ----------
    path : str or Path
        The file, for the messages.
    elements : dict
        As :func:`read_ply_elements` returns them.
    normals : bool, optional
        Also return the ``nx, ny, nz`` properties (None where absent).

    Returns
    -------
    vertices : ndarray, shape (n, 3)
    normals : ndarray, shape (n, 3), or None
        Only with ``normals=True``.
    """
    vertex = elements.get("vertex")
    if vertex is None:
        raise ValueError(f"{path}: the PLY file has no 'vertex' element")
    missing = [c for c in "xyz" if c not in vertex or isinstance(vertex[c], _Lists)]
    if missing:
        raise ValueError(
            f"{path}: the PLY 'vertex' element has no {'/'.join(missing)} coordinate "
            f"propert{'y' if len(missing) == 1 else 'ies'} (it has: {', '.join(vertex) or 'none'})"
        )
    points = np.column_stack([vertex[c] for c in "xyz"]).astype(np.float64)
    if len(points) == 0:
        raise ValueError(f"{path}: the PLY file has no vertices")
    points = _checked_points(points, path)
    if not normals:
        return points
    if all(c in vertex and not isinstance(vertex[c], _Lists) for c in ("nx", "ny", "nz")):
        return points, np.column_stack([vertex[c] for c in ("nx", "ny", "nz")]).astype(np.float64)
    return points, None


def _ply_faces(path, elements, n_vertices):
    face = elements.get("face")
    if face is None:
        raise ValueError(
            f"{path}: the PLY file has no 'face' element (it holds: "
            f"{', '.join(elements) or 'nothing'}); read it with read_points"
        )
    lists = [face[n] for n in _FACE_PROPERTY_NAMES if n in face]
    if not lists:
        lists = [column for column in face.values() if isinstance(column, _Lists)]
    if len(lists) != 1 or not isinstance(lists[0], _Lists):
        raise ValueError(
            f"{path}: the PLY 'face' element has no vertex_indices list property "
            f"(it has: {', '.join(face) or 'none'})"
        )
    values = lists[0].values
    if values.size and (np.issubdtype(values.dtype, np.floating)):
        raise ValueError(f"{path}: the PLY face list holds non-integer vertex indices")
    faces = _fan_triangulate(lists[0], path)
    return _checked_faces(faces, n_vertices, path)


def _write_ply(path, columns, faces=None, *, binary=True, comments=()):
    plyfile = _plyfile()

    names = list(columns)
    vertex = np.empty(len(columns["x"]), dtype=[(n, "<f8") for n in names])
    for name in names:
        vertex[name] = columns[name]
    elements = [plyfile.PlyElement.describe(vertex, "vertex")]
    if faces is not None:
        face = np.empty(len(faces), dtype=[("vertex_indices", "<i4", (3,))])
        face["vertex_indices"] = faces
        elements.append(plyfile.PlyElement.describe(face, "face", len_types={"vertex_indices": "u1"}))
    data = plyfile.PlyData(elements, text=not binary, byte_order="<", comments=list(comments))

    def write(stream):
        if binary:
            data.write(stream)
            return
        # plyfile writes ASCII lists one row at a time (seconds for a bunny);
        # it writes the header, NumPy the rows.
        stream.write((data.header + "\n").encode("ascii"))
        np.savetxt(stream, np.column_stack([vertex[n] for n in names]), fmt="%.17g")
        if faces is not None:
            rows = np.column_stack([np.full(len(faces), 3), faces])
            np.savetxt(stream, rows, fmt="%d")

    _write_atomically(path, write)


# ---------------------------------------------------------------------------
# OBJ


def _read_obj(path):
    """Vertices and (fan-triangulated) faces of an OBJ file; faces None if it has none."""
    path = _existing_file(path)
    text = path.read_bytes().decode("utf-8", errors="replace").replace("\\\r\n", " ").replace("\\\n", " ")
    vertices = []
    face_rows = []  # token lists
    face_base = []  # the number of vertices defined before each face (for negative indices)
    for number, line in enumerate(text.splitlines(), start=1):
        parts = line.split()
        if not parts:
            continue
        key = parts[0]
        if key == "v":
            if len(parts) < 4:
                raise ValueError(f"{path}: line {number}: a 'v' line needs x y z, got {line.strip()!r}")
            vertices.append(parts[1:4])
        elif key == "f":
            face_rows.append(parts[1:])
            face_base.append(len(vertices))
    if not vertices:
        raise ValueError(f"{path}: no vertices ('v' lines) in the OBJ file")
    try:
        points = np.array(vertices, dtype=np.float64)
    except ValueError as error:
        raise ValueError(f"{path}: a 'v' line holds something that is not a number ({error})") from None
    points = _checked_points(points, path)
    if not face_rows:
        return points, None
    lengths = np.fromiter(map(len, face_rows), dtype=np.int64, count=len(face_rows))
    tokens = [t.partition("/")[0] for t in itertools.chain.from_iterable(face_rows)]
    try:
        indices = np.array(tokens, dtype=np.int64)
    except ValueError as error:
        raise ValueError(f"{path}: an 'f' line holds a vertex index that is not an integer ({error})") from None
    base = np.repeat(np.asarray(face_base, dtype=np.int64), lengths)
    if np.any(indices == 0):
        raise ValueError(f"{path}: an 'f' line has vertex index 0 (OBJ indices start at 1)")
    indices = np.where(indices > 0, indices - 1, base + indices)
    if np.any(indices < 0):
        raise ValueError(f"{path}: an 'f' line has a negative index reaching before the first vertex")
    faces = _fan_triangulate(_Lists(lengths, indices), path)
    return points, _checked_faces(faces, len(points), path)


def _write_obj(path, points, faces=None, normals=None):
    def write(stream):
        stream.write(b"# written by surfrec_edu\n")
        stream.write(f"# {len(points)} vertices, {0 if faces is None else len(faces)} faces\n".encode())
        np.savetxt(stream, points, fmt="v %.17g %.17g %.17g")
        if normals is not None:
            np.savetxt(stream, normals, fmt="vn %.17g %.17g %.17g")
        if faces is not None:
            np.savetxt(stream, faces + 1, fmt="f %d %d %d")

    _write_atomically(path, write)


# ---------------------------------------------------------------------------
# XYZ / PTS


def _read_xyz(path):
    path = _existing_file(path)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
            table = np.loadtxt(path, comments="#", ndmin=2, dtype=np.float64)
    except ValueError as error:
        raise ValueError(f"{path}: not a table of numbers ({error})") from None
    if table.size == 0:
        raise ValueError(f"{path}: no points in the file (only comments or blank lines)")
    if table.shape[1] not in (3, 6):
        raise ValueError(
            f"{path}: expected 3 columns (x y z) or 6 (x y z nx ny nz) per line, got {table.shape[1]}"
        )
    points = _checked_points(table[:, :3], path)
    normals = table[:, 3:6] if table.shape[1] == 6 else None
    return points, normals


def _write_xyz(path, points, normals=None):
    table = points if normals is None else np.column_stack([points, normals])

    def write(stream):
        np.savetxt(stream, table, fmt="%.17g")

    _write_atomically(path, write)


# ---------------------------------------------------------------------------
# public API


def read_points(path, *, return_normals=False):
    """Read a point set (the vertices of any supported file).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.ply``, ``.obj``, ``.xyz``, ``.pts`` or ``.txt`` file. Of a mesh
        file, all vertices are returned (also those no face uses).
    return_normals : bool, optional
        Also return the normals stored in the file (PLY ``nx ny nz``, OBJ
        ``vn`` lines when there is one per vertex, or columns 4-6 of an XYZ
        file), or None when it stores none.

    Returns
    -------
    points : ndarray of float64, shape (n, 3)
    normals : ndarray of float64, shape (n, 3) or None
        Only with ``return_normals=True``.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If the suffix is unknown, the file is empty, is not a PLY file
        although named ``.ply``, has no ``vertex`` element or no x/y/z
        properties, has a wrong number of columns, or holds NaN or infinite
        coordinates. The message names the file.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "three.xyz"
    >>> write_points(path, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    >>> read_points(path).shape
    (3, 3)
    """
    suffix = _suffix(path, POINT_SUFFIXES, "point")
    if suffix == ".ply":
        _, elements = read_ply_elements(path)
        points, normals = ply_vertex_arrays(path, elements, normals=True)
    elif suffix == ".obj":
        points, _ = _read_obj(path)
        normals = _obj_normals(path, len(points)) if return_normals else None
    else:
        points, normals = _read_xyz(path)
    return (points, normals) if return_normals else points


def _obj_normals(path, n):
    normals = [line.split()[1:4] for line in Path(path).read_text(errors="replace").splitlines()
               if line.startswith("vn ")]
    if len(normals) != n:
        return None
    return np.array(normals, dtype=np.float64)


def read_mesh(path):
    """Read a triangle mesh from a PLY or OBJ file.

    Polygons are split into triangle fans ``(v0, v1, v2), (v0, v2, v3), ...``.
    All vertices of the file are kept, in file order, including vertices no
    face uses (``bun_zipper.ply`` has 35,947 vertices of which faces use
    34,834), so that indices into the file stay valid.

    OBJ ``f`` lines may use the forms ``f 1 2 3``, ``f 1/4/7 ...``,
    ``f 1//7 ...`` and negative (relative) indices; texture coordinates and
    normals are ignored.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.ply`` (ASCII or binary) or ``.obj`` file.

    Returns
    -------
    vertices : ndarray of float64, shape (n, 3)
    faces : ndarray of int64, shape (m, 3)
        Indices into ``vertices``, starting at 0.

    Raises
    ------
    FileNotFoundError
        If the file does not exist.
    ValueError
        If the suffix is not ``.ply`` or ``.obj``, the file is empty, not a
        PLY file, has no vertices or no faces, a face has fewer than three
        corners, an index is out of range, or a coordinate is NaN. The
        message names the file. Triangles that repeat a vertex (zero-area
        faces, as scikit-image and Open3D write them) are read as they are;
        :func:`surfrec_edu.foundations.mesh.clean` removes them.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "triangle.obj"
    >>> write_mesh(path, [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    >>> vertices, faces = read_mesh(path)
    >>> faces
    array([[0, 1, 2]])
    """
    suffix = _suffix(path, MESH_SUFFIXES, "mesh")
    if suffix == ".ply":
        _, elements = read_ply_elements(path)
        vertices = ply_vertex_arrays(path, elements)
        faces = _ply_faces(path, elements, len(vertices))
    else:
        vertices, faces = _read_obj(path)
        if faces is None:
            raise ValueError(f"{path}: no faces ('f' lines) in the OBJ file; read it with read_points")
    return vertices, faces


def write_points(path, points, normals=None, *, binary=True):
    """Write a point set, optionally with normals.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.ply``, ``.obj`` (``v`` and ``vn`` lines), ``.xyz``, ``.pts``
        or ``.txt`` (``x y z [nx ny nz]`` per line) file; its folder must
        exist. An existing file is replaced atomically.
    points : array_like, shape (n, 3)
    normals : array_like, shape (n, 3), optional
    binary : bool, optional
        PLY only: binary little-endian (default) or ASCII.

    Raises
    ------
    ValueError
        If the suffix is unknown, or the arrays have the wrong shapes or
        non-finite values.
    FileNotFoundError
        If the folder does not exist.

    Notes
    -----
    Coordinates are written as doubles (binary PLY) or with 17 significant
    digits (text formats), so that reading the file back gives the same
    float64 values.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "points.ply"
    >>> write_points(path, [[0, 0, 0], [1, 2, 3]], normals=[[0, 0, 1], [0, 0, 1]])
    >>> read_points(path, return_normals=True)[1][1]
    array([0., 0., 1.])
    """
    suffix = _suffix(path, POINT_SUFFIXES, "point")
    points = as_points(points, dim=3)
    if normals is not None:
        normals = as_points(normals, dim=3, name="normals")
        if len(normals) != len(points):
            raise ValueError(f"normals must have one row per point: {len(normals)} != {len(points)}")
    if suffix == ".ply":
        columns = dict(zip("xyz", points.T))
        if normals is not None:
            columns.update(zip(("nx", "ny", "nz"), normals.T))
        _write_ply(path, columns, binary=binary, comments=["written by surfrec_edu"])
    elif suffix == ".obj":
        _write_obj(path, points, normals=normals)
    else:
        _write_xyz(path, points, normals)


def write_mesh(path, vertices, faces, *, binary=True):
    """Write a triangle mesh to a PLY or OBJ file.

    Parameters
    ----------
    path : str or os.PathLike
        A ``.ply`` or ``.obj`` file; its folder must exist. An existing file
        is replaced atomically.
    vertices : array_like, shape (n, 3)
    faces : array_like, shape (m, 3)
        Indices into ``vertices``, starting at 0.
    binary : bool, optional
        PLY only: binary little-endian (default) or ASCII. OBJ is always text.

    Raises
    ------
    ValueError
        If the suffix is not ``.ply`` or ``.obj`` (point formats cannot store
        faces), or the arrays are invalid (shape, NaN, indices out of range,
        triangles repeating a vertex).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "triangle.ply"
    >>> write_mesh(path, [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], binary=False)
    >>> read_mesh(path)[1].shape
    (1, 3)
    """
    suffix = Path(path).suffix.lower()
    if suffix in _XYZ_SUFFIXES:
        raise ValueError(f"{os.fspath(path)}: a {suffix} file cannot store faces; use .ply or .obj")
    _suffix(path, MESH_SUFFIXES, "mesh")
    vertices = as_points(vertices, dim=3, name="vertices")
    faces = _as_index_array(faces, 3, "faces", len(vertices))
    if suffix == ".ply":
        if len(vertices) > np.iinfo(np.int32).max:
            raise ValueError("too many vertices for a PLY file with 32-bit indices")
        _write_ply(path, dict(zip("xyz", vertices.T)), faces, binary=binary,
                   comments=["written by surfrec_edu"])
    else:
        _write_obj(path, vertices, faces)
