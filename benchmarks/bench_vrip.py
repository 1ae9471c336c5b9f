"""Curless-Levoy merging of the ten bunny scans, against Open3D's UniformTSDFVolume.

Target (issue #5): the ten aligned scans into a grid of 256 voxels along the
longest side, at most about 3x the time of Open3D's ``UniformTSDFVolume``
(``requirements-bench.txt`` installs open3d 0.20.0) on the same scans and
grid, measured in this run.

What is timed, from the same ten depth maps (:func:`vrip.depth_map`, the
rasterised orthographic range images, built once and timed separately):

* ``integrate``: :func:`vrip.integrate`, the cumulative D and W only, against
  Open3D's ``integrate`` of the same depth maps (as depth images of a
  pinhole camera 10 m away with a 0.5 mm pixel at the object: Open3D has no
  orthographic camera), with the same truncation distance;
* ``merge``: :func:`vrip.merge` with carving, hole filling and marching
  cubes, against Open3D's integration plus ``extract_triangle_mesh`` (which
  neither carves nor fills holes), with the turntable scans named by hand
  (``carve_free=turntable``, comparable with earlier runs);
* ``merge_default``: the same with the default carving rule, which checks
  every empty pixel against the other scans (a second carving pass).

Open3D's volume is cubic (256^3 voxels of the same size); ours fits the
bunny's box (256 x 254 x 205). Open3D runs multi-threaded (OpenMP), ours is
NumPy. Repetitions are interleaved; medians reported. Prints one JSON object.

Run: ``SURFREC_DATA=... .venv/bin/python benchmarks/bench_vrip.py [--repeat 3]``
"""

import argparse
import json
import statistics

import numpy as np

from harness import timed

from surfrec_edu import datasets
from surfrec_edu.foundations import mesh
from surfrec_edu.scans import vrip


def open3d_inputs(maps, distance=10.0):
    """Depth images and cameras for Open3D that see what each depth map holds."""
    import open3d as o3d

    frames = []
    flip = np.diag([1.0, -1.0, -1.0])                    # view (scanner at +z) to camera axes
    for dm in maps:
        h, w = dm.depth.shape
        centre = np.array([dm.offset[0] + dm.pixel * (w - 1) / 2,
                           dm.offset[1] + dm.pixel * (h - 1) / 2, distance])
        depth = np.where(np.isfinite(dm.depth), distance - dm.depth, 0.0)[::-1]
        focal = distance / dm.pixel
        intrinsic = o3d.camera.PinholeCameraIntrinsic(w, h, focal, focal, (w - 1) / 2, (h - 1) / 2)
        extrinsic = np.eye(4)
        extrinsic[:3, :3] = flip @ dm.rotation
        extrinsic[:3, 3] = -flip @ centre
        color = o3d.geometry.Image(np.zeros((h, w, 3), dtype=np.uint8))
        image = o3d.geometry.RGBDImage.create_from_color_and_depth(
            color, o3d.geometry.Image(np.ascontiguousarray(depth, dtype=np.float32)),
            depth_scale=1.0, depth_trunc=2 * distance, convert_rgb_to_intensity=False)
        frames.append((image, intrinsic, extrinsic))
    return frames


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--resolution", type=int, default=256)
    args = parser.parse_args()

    scans = datasets.load_bunny_scans(aligned=True)
    turntable = [s.name.startswith("bun") for s in scans]
    depth_maps_s, maps = timed(lambda: [vrip.depth_map(s) for s in scans])
    points = np.concatenate([vrip._map_points(dm) for dm in maps])
    grid = vrip.Grid.fit(points, args.resolution)
    truncation = 4 * grid.spacing

    try:
        import open3d as o3d
        frames = open3d_inputs(maps)
    except ImportError:
        o3d = None

    def ours_integrate():
        return vrip.integrate(maps, grid, truncation=truncation)

    def ours_merge():
        return vrip.merge(maps, grid=grid, truncation=truncation, carve_free=turntable)

    def ours_merge_default():       # the default carving rule: pixels checked
        return vrip.merge(maps, grid=grid, truncation=truncation)

    def theirs(extract):
        volume = o3d.pipelines.integration.UniformTSDFVolume(
            length=grid.spacing * args.resolution, resolution=args.resolution,
            sdf_trunc=truncation, color_type=o3d.pipelines.integration.TSDFVolumeColorType.NoColor,
            origin=grid.origin - 0.5 * grid.spacing)
        for image, intrinsic, extrinsic in frames:
            volume.integrate(image, intrinsic, extrinsic)
        return volume.extract_triangle_mesh() if extract else volume

    times = {"ours_integrate": [], "ours_merge": [], "ours_merge_default": [],
             "open3d_integrate": [], "open3d_merge": []}
    merged = default = o3d_mesh = None
    for _ in range(args.repeat):
        for key, func in [("ours_integrate", ours_integrate), ("ours_merge", ours_merge),
                          ("ours_merge_default", ours_merge_default),
                          ("open3d_integrate", (lambda: theirs(False)) if o3d else None),
                          ("open3d_merge", (lambda: theirs(True)) if o3d else None)]:
            if func is None:
                continue
            seconds, value = timed(func)
            times[key].append(seconds)
            if key == "ours_merge":
                merged = value
            if key == "ours_merge_default":
                default = value
            if key == "open3d_merge":
                o3d_mesh = value
    med = {k: statistics.median(v) for k, v in times.items() if v}

    bunny = datasets.load_bunny()
    used = np.unique(bunny.faces)
    vertices, faces = merged
    d = mesh.point_mesh_distance(bunny.vertices[used], vertices, faces)
    back = mesh.point_mesh_distance(vertices, bunny.vertices, bunny.faces)
    areas = mesh.face_areas(vertices, faces)
    far = areas[back[faces].max(axis=1) > 1e-3].sum() / areas.sum()
    result = {
        "resolution": args.resolution, "grid_shape": list(grid.shape),
        "voxel_mm": round(grid.spacing * 1e3, 4), "truncation_mm": round(truncation * 1e3, 4),
        "repeat": args.repeat, "depth_maps_s": round(depth_maps_s, 3),
        **{f"{k}_s": round(v, 3) for k, v in med.items()},
        "ours_faces": int(len(faces)), "ours_genus": int(mesh.genus(faces)),
        "ours_components": int(len(np.unique(mesh.connected_components(faces)))),
        "zipper_to_ours_median_mm": round(float(np.median(d)) * 1e3, 4),
        "zipper_to_ours_p99_mm": round(float(np.percentile(d, 99)) * 1e3, 4),
        "ours_area_farther_than_1mm": round(float(far), 4),
        "default_rule_genus": int(mesh.genus(default[1])),
        "default_rule_components": int(len(np.unique(mesh.connected_components(default[1])))),
    }
    if o3d is not None:
        result["ratio_integrate"] = round(med["ours_integrate"] / med["open3d_integrate"], 2)
        result["ratio_merge"] = round(med["ours_merge"] / med["open3d_merge"], 2)
        ov, of = np.asarray(o3d_mesh.vertices), np.asarray(o3d_mesh.triangles)
        d3 = mesh.point_mesh_distance(bunny.vertices[used], ov, of)
        result["open3d_faces"] = int(len(of))
        result["zipper_to_open3d_median_mm"] = round(float(np.median(d3)) * 1e3, 4)
        result["zipper_to_open3d_p99_mm"] = round(float(np.percentile(d3, 99)) * 1e3, 4)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
