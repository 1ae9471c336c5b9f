"""The ``surfrec`` command: the course's methods on your own point clouds.

::

    surfrec methods                          list the reconstruction methods
    surfrec info FILE                        what a point or mesh file holds
    surfrec reconstruct IN OUT [--method M]  points (PLY/OBJ/XYZ) -> a mesh file
    surfrec register SOURCE TARGET [-o OUT]  ICP: the rigid motion taking SOURCE onto TARGET
    surfrec merge SCAN... -o OUT [--conf C]  Curless-Levoy merge of Stanford range grids
    surfrec student [--out DIR]              the student edition of the notebooks

``reconstruct`` reads the points (and normals, where the file has them and the
method uses them), merges duplicate points with a warning (the algorithms
refuse duplicates), runs the method, writes the mesh (PLY or OBJ, by the
suffix of OUT) and prints the facts of :func:`surfrec_edu.mesh.summary`.
Errors in the input are reported in one line, with exit status 2. No
command writes over one of its inputs; files are written atomically
(a temporary file, then a rename), and progress goes to standard error.

Examples
--------
>>> main(["methods"])  # doctest: +ELLIPSIS
crust ...
0
"""

import argparse
import json
import sys
import time
import warnings

import numpy as np

from .methods import METHODS, available as _available, reconstruct

__all__ = ["main"]


def _progress(message):
    print(f"surfrec: {message}", file=sys.stderr, flush=True)


def _facts(facts, keys):
    """The chosen entries of :func:`surfrec_edu.mesh.summary`, as plain JSON values."""
    return {key: (facts[key].item() if hasattr(facts[key], "item") else facts[key]) for key in keys}


def _refuse_overwriting(output, inputs):
    from pathlib import Path

    target = Path(output).resolve()
    for name in inputs:
        if Path(name).resolve() == target:
            raise ValueError(f"refusing to write over the input {name}: choose another output file")


def _cmd_methods(args):
    for name, method in METHODS.items():
        state = "" if method.available() else "  (not in this version)"
        normals = "  uses normals" if method.uses_normals else ""
        print(f"{name:14s} {method.chapter:11s} surfrec_edu.{method.module}{normals}{state}")
    return 0


def _cmd_info(args):
    from surfrec_edu import io, mesh

    try:
        vertices, faces = io.read_mesh(args.file)
    except ValueError:
        vertices, faces = io.read_points(args.file), np.zeros((0, 3), dtype=np.int64)
    info = {"file": str(args.file), "n_points": int(len(vertices)),
            "bounding_box": [vertices.min(0).tolist(), vertices.max(0).tolist()] if len(vertices) else None,
            "n_duplicate_points": int(len(vertices) - len(np.unique(vertices, axis=0)))}
    if len(faces):
        facts = mesh.summary(vertices, faces)
        info.update(_facts(facts, facts))
    print(json.dumps(info, indent=2))
    return 0


def _cmd_reconstruct(args):
    from surfrec_edu import datasets, io, mesh, normals as normals_module

    _refuse_overwriting(args.output, [args.input])
    _progress(f"reading {args.input}")
    points, normals = io.read_points(args.input, return_normals=True)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        points, keep = datasets.remove_duplicates(points, return_index=True)
    for warning in caught:
        print(f"surfrec: warning: {warning.message}", file=sys.stderr)
    if normals is not None:
        normals = normals[keep]
    method = METHODS.get(args.method)
    if method is not None and method.uses_normals and normals is None and method.available():
        estimated = normals_module.estimate_normals(points, k=args.k)
        normals = normals_module.orient_normals(points, estimated, k=args.k)
        print(f"surfrec: estimated and oriented normals from {args.k} neighbours", file=sys.stderr)
    _progress(f"reconstructing {len(points):,} points with {args.method}")
    start = time.perf_counter()
    vertices, faces = reconstruct(points, args.method, normals=normals)
    seconds = time.perf_counter() - start
    used = np.unique(faces)
    if len(used) < len(vertices):                 # write only the vertices the faces use
        remap = np.full(len(vertices), -1, dtype=np.int64)
        remap[used] = np.arange(len(used))
        vertices, faces = vertices[used], remap[faces]
    io.write_mesh(args.output, vertices, faces)
    facts = mesh.summary(vertices, faces)
    keys = ["n_vertices", "n_faces", "n_components", "closed", "edge_manifold", "oriented", "genus"]
    report = {"method": args.method, "seconds": round(seconds, 3), "input_points": int(len(points))}
    report.update(_facts(facts, keys))
    print(json.dumps(report, indent=2))
    return 0


def _cmd_register(args):
    from surfrec_edu import icp, io

    inputs = [args.source, args.target]
    if args.output:
        _refuse_overwriting(args.output, inputs)
    _progress(f"reading {args.source} and {args.target}")
    source = io.read_points(args.source)
    target = io.read_points(args.target)
    _progress(f"ICP ({args.method}) of {len(source):,} onto {len(target):,} points")
    result = icp.icp(source, target, method=args.method, max_iterations=args.iterations,
                     max_distance=args.max_distance)
    if args.output:
        moved = icp.transform_points(result.transform, source)
        io.write_points(args.output, moved)
    print(json.dumps({"transform": np.round(result.transform, 12).tolist(),
                      "rmse": float(result.rmse), "iterations": int(result.iterations),
                      "converged": bool(result.converged),
                      "rotation_degrees": float(np.degrees(icp.rotation_angle(result.transform)))},
                     indent=2))
    return 0


def _cmd_merge(args):
    from pathlib import Path

    from surfrec_edu import io, mesh, range_images, vrip

    _refuse_overwriting(args.output, list(args.scans) + ([args.conf] if args.conf else []))
    poses = range_images.read_stanford_conf(args.conf) if args.conf else {}
    scans = []
    for name in args.scans:
        key = Path(name).stem
        if args.conf and key not in poses:
            raise ValueError(f"{args.conf} has no pose for {key}")
        _progress(f"reading {name}")
        scan = range_images.read_stanford_range_grid(name, pose=poses.get(key))
        scans.append(scan.to_world())
    _progress(f"merging {len(scans)} scans into a grid of {args.resolution} voxels along the longest side")
    start = time.perf_counter()
    vertices, faces = vrip.merge(scans, resolution=args.resolution)
    seconds = time.perf_counter() - start
    io.write_mesh(args.output, vertices, faces)
    facts = mesh.summary(vertices, faces)
    keys = ["n_vertices", "n_faces", "n_components", "closed", "edge_manifold", "genus"]
    report = {"scans": len(scans), "seconds": round(seconds, 3)}
    report.update(_facts(facts, keys))
    print(json.dumps(report, indent=2))
    return 0


def _cmd_student(args):
    from surfrec_edu import editions

    written = editions.write_student_notebooks(args.notebooks, args.out)
    print(f"wrote {len(written)} student notebooks to {args.out}")
    return 0


def _parser():
    parser = argparse.ArgumentParser(
        prog="surfrec", description="The course's methods on your own point clouds, meshes and range scans.")
    commands = parser.add_subparsers(dest="command", required=True)
    commands.add_parser("methods", help="list the reconstruction methods").set_defaults(run=_cmd_methods)
    info = commands.add_parser("info", help="what a point or mesh file holds (JSON)")
    info.add_argument("file")
    info.set_defaults(run=_cmd_info)
    rec = commands.add_parser("reconstruct", help="reconstruct a surface from a point file")
    rec.add_argument("input", help="points: .ply, .obj, .xyz, .pts or .txt")
    rec.add_argument("output", help="mesh: .ply or .obj")
    rec.add_argument("--method", default="cocone", choices=sorted(METHODS))
    rec.add_argument("--k", type=int, default=15,
                     help="neighbours for normal estimation when the file has no normals (15)")
    rec.set_defaults(run=_cmd_reconstruct)
    reg = commands.add_parser("register", help="rigid registration by ICP (prints the 4x4 transform)",
                              description="Find the rigid motion taking the SOURCE points onto the "
                                          "TARGET points with iterative closest point.")
    reg.add_argument("source", help="points to move: .ply, .obj, .xyz, .pts or .txt")
    reg.add_argument("target", help="points to move them onto")
    reg.add_argument("-o", "--output", help="also write the moved source points here")
    reg.add_argument("--method", default="point_to_plane", choices=["point_to_point", "point_to_plane"])
    reg.add_argument("--iterations", type=int, default=50, help="at most this many (50)")
    reg.add_argument("--max-distance", type=float, default=None,
                     help="ignore pairs farther apart than this (default: chosen from the data)")
    reg.set_defaults(run=_cmd_register)
    mrg = commands.add_parser("merge", help="merge range scans into one surface (Curless-Levoy)",
                              description="Merge Stanford-style PLY range grids into one closed mesh "
                                          "by volumetric integration of signed distances.")
    mrg.add_argument("scans", nargs="+", help="range grids, e.g. bun000.ply bun045.ply ...")
    mrg.add_argument("-o", "--output", required=True, help="the merged mesh: .ply or .obj")
    mrg.add_argument("--conf", help="a Stanford .conf file with the scans' poses")
    mrg.add_argument("--resolution", type=int, default=256,
                     help="voxels along the longest side (256)")
    mrg.set_defaults(run=_cmd_merge)
    student = commands.add_parser("student", help="write the student edition of the notebooks")
    student.add_argument("--notebooks", default="notebooks")
    student.add_argument("--out", default="_build/student/notebooks")
    student.set_defaults(run=_cmd_student)
    return parser


def main(argv=None):
    """Run the ``surfrec`` command.

    Parameters
    ----------
    argv : list of str, optional
        The arguments (``sys.argv[1:]`` by default).

    Returns
    -------
    int
        The exit status: 0 on success, 2 for bad input or usage.
    """
    args = _parser().parse_args(argv)
    try:
        return args.run(args)
    except (ValueError, TypeError, FileNotFoundError, OSError) as error:
        print(f"surfrec: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":                       # pragma: no cover
    sys.exit(main())
