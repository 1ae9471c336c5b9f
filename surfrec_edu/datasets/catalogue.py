"""The real data of the course: which files there are and where each comes from.

The Stanford bunny's ten range scans and zippered mesh come in one archive
from the Stanford 3D Scanning Repository; the test meshes and the power
crust samples are single files from pinned commits of public repositories.
:data:`REMOTE_FILES` names every file by its path in the course's data
folder layout, the layout of ``surfrec_edu/data/SHA256SUMS.txt``.
"""

__all__ = ["BASE_URLS", "BUNNY_SCANS", "MODELS", "POWERCRUST_SAMPLES", "REMOTE_FILES"]


#: Where each source's files are downloaded from. Change an entry (for
#: example to a mirror, or to a local test server) to download from there;
#: the files' paths below each base URL stay the same.
BASE_URLS = {
    "stanford": "http://graphics.stanford.edu/pub/3Dscanrep/",
    "common-3d-test-models": (
        "https://raw.githubusercontent.com/alecjacobson/common-3d-test-models/"
        "8a4f8642acaf43f9cd7b67858a1502e1055ef202/"
    ),
    "armadillo": (
        "https://raw.githubusercontent.com/rohan-sawhney/mesh-saliency/"
        "45bbaaa6742bb562301ed5338a22db9144f8ef8e/"
    ),
    "powercrust": (
        "https://raw.githubusercontent.com/kubkon/powercrust/"
        "4b416efca9b50f57378508b671764f4ea51e6adf/"
    ),
}

#: The ten Stanford range scans, in the order of ``bun.conf``.
BUNNY_SCANS = ("bun000", "bun045", "bun090", "bun180", "bun270",
               "top2", "top3", "bun315", "chin", "ear_back")

#: ``load_model`` names and the files they read.
MODELS = {
    "fandisk": "common-3d-test-models/fandisk.obj",
    "rocker-arm": "common-3d-test-models/rocker-arm.obj",
    "stanford-bunny": "common-3d-test-models/stanford-bunny.obj",
    "armadillo": "armadillo_decimated/armadillo.obj",
}

#: ``load_powercrust_sample`` names and the files they read.
POWERCRUST_SAMPLES = {
    "hotdogs": "powercrust_samples/hotdogs.pts",
    "knot": "powercrust_samples/knot.pts",
}


def _remote_files():
    """Data-folder path -> (source, path below the base URL, member of the archive or None)."""
    table = {}
    data = [f"{s}.ply" for s in BUNNY_SCANS] + ["bun.conf", "README"]
    reconstruction = ["bun_zipper.ply", "bun_zipper_res2.ply", "bun_zipper_res3.ply",
                      "bun_zipper_res4.ply", "README"]
    for folder, names in (("data", data), ("reconstruction", reconstruction)):
        for name in names:
            table[f"stanford_bunny/{folder}/{name}"] = ("stanford", "bunny.tar.gz", f"bunny/{folder}/{name}")
    table["common-3d-test-models/fandisk.obj"] = ("common-3d-test-models", "data/fandisk.obj", None)
    table["common-3d-test-models/stanford-bunny.obj"] = ("common-3d-test-models", "data/stanford-bunny.obj", None)
    table["common-3d-test-models/rocker-arm.obj"] = ("common-3d-test-models", "rocker-arm.obj", None)
    table["armadillo_decimated/armadillo.obj"] = ("armadillo", "armadillo.obj", None)
    for name in ("hotdogs", "knot"):
        table[f"powercrust_samples/{name}.pts"] = ("powercrust", f"samples/{name}.pts", None)
    return table


#: Every file :func:`~surfrec_edu.datasets.fetch` knows: its path in the data
#: folder -> ``(source, path below BASE_URLS[source], member of the archive
#: at that path, or None for a plain file)``.
REMOTE_FILES = _remote_files()
