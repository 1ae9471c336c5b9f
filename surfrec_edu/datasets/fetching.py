"""Finding the real data: the data folder, the cache, downloads and checksums.

Files are looked up by their path in the course's data folder layout (for
example ``stanford_bunny/data/bun000.ply``), first in the folder named by
the environment variable ``SURFREC_DATA`` (read-only: nothing is ever
written there), then in a cache folder (:func:`cache_dir`: ``SURFREC_CACHE``,
else ``$XDG_CACHE_HOME/surfrec_edu``, else ``~/.cache/surfrec_edu``). A file
found in neither is downloaded once from its original source
(:data:`~surfrec_edu.datasets.catalogue.BASE_URLS`) into the cache. Every
file, wherever found, is checked against the SHA-256 sum the package ships
(``surfrec_edu/data/SHA256SUMS.txt``, read with :mod:`importlib.resources`);
a mismatch raises :class:`ChecksumError`. When a file is absent and cannot
be downloaded, :class:`DataUnavailableError` says what to download, from
where, and where to put it.
"""

import functools
import hashlib
import http.client
import importlib.resources
import os
import secrets
import shutil
import sys
import tarfile
import urllib.error
import urllib.request
from pathlib import Path, PurePosixPath

from .catalogue import BASE_URLS, REMOTE_FILES

__all__ = ["fetch", "data_dir", "cache_dir", "DataUnavailableError", "ChecksumError",
           "DOWNLOAD_TIMEOUT"]


class DataUnavailableError(FileNotFoundError):
    """A data file is neither in ``SURFREC_DATA`` nor in the cache, and could not be downloaded."""


class ChecksumError(ValueError):
    """A data file's SHA-256 sum differs from the one the package ships."""


#: Seconds to wait for a server before giving up. To change it, set
#: ``surfrec_edu.datasets.fetching.DOWNLOAD_TIMEOUT`` (the name re-exported by
#: ``surfrec_edu.datasets`` is a copy of the number).
DOWNLOAD_TIMEOUT = 60


@functools.lru_cache(maxsize=1)
def _checksums():
    text = importlib.resources.files("surfrec_edu").joinpath("data/SHA256SUMS.txt").read_text()
    sums = {}
    for line in text.splitlines():
        parts = line.split(None, 1)
        if len(parts) == 2:
            sums[str(PurePosixPath(parts[1].strip().lstrip("*")))] = parts[0].lower()
    return sums


def data_dir():
    """The read-only data folder named by ``SURFREC_DATA``, or None when unset.

    Returns
    -------
    pathlib.Path or None
    """
    value = os.environ.get("SURFREC_DATA")
    return Path(value).expanduser() if value else None


def cache_dir():
    """The folder downloads go to.

    ``SURFREC_CACHE`` when set, else ``$XDG_CACHE_HOME/surfrec_edu``, else
    ``~/.cache/surfrec_edu``. It is created when something is downloaded.

    Returns
    -------
    pathlib.Path
    """
    value = os.environ.get("SURFREC_CACHE")
    if value:
        return Path(value).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg).expanduser() if xdg else Path.home() / ".cache"
    return base / "surfrec_edu"


def _url(name):
    source, remote, _ = REMOTE_FILES[name]
    return BASE_URLS[source].rstrip("/") + "/" + remote


_VERIFIED = set()


def _sha256(path):
    digest = hashlib.sha256()
    with open(path, "rb") as stream:
        for block in iter(lambda: stream.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _verify(path, name):
    """Raise ChecksumError unless ``path`` has the SHA-256 sum listed for ``name``."""
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key in _VERIFIED:
        return
    expected, actual = _checksums()[name], _sha256(path)
    if actual != expected:
        raise ChecksumError(
            f"{path}: SHA-256 {actual} does not match the expected {expected} for {name}; "
            f"the file is damaged or a different version. Replace it with the file from "
            f"{_url(name)}" + (" (or delete it: it will be downloaded again)"
                               if not _inside(path, data_dir()) else "")
        )
    _VERIFIED.add(key)


def _inside(path, folder):
    if folder is None:
        return False
    try:
        Path(path).resolve().relative_to(Path(folder).resolve())
        return True
    except ValueError:
        return False


def _instructions(name, reason):
    _, _, member = REMOTE_FILES[name]
    url, target = _url(name), cache_dir() / name
    env = data_dir()
    if member is None:
        how = f"download {url}\n    and save it as {target}"
    else:
        how = (f"download {url},\n    extract its member {member}\n    and save it as {target}"
               f"\n    (the archive's {PurePosixPath(member).parts[0]}/ folder is "
               f"{PurePosixPath(name).parts[0]}/ here)")
    return (
        f"The data file {name} is not available: {reason}.\n"
        f"Looked in SURFREC_DATA ({env if env else 'not set'}) and in the cache folder {cache_dir()}.\n"
        f"To fix this, either\n  - {how}, or\n"
        f"  - set the environment variable SURFREC_DATA to a folder holding {name}\n"
        f"    (the course's data folder, laid out like the list in surfrec_edu/data/SHA256SUMS.txt)."
    )


def fetch(name, *, download=True):
    """The local path of a data file, downloading it into the cache if needed.

    Parameters
    ----------
    name : str
        The file's path in the data folder layout, for example
        ``"stanford_bunny/data/bun000.ply"`` (see
        ``surfrec_edu/data/SHA256SUMS.txt`` for the list).
    download : bool, optional
        Allow downloading a missing file.

    Returns
    -------
    pathlib.Path
        ``$SURFREC_DATA/name`` if that file exists, else the cached copy; its
        SHA-256 sum checked (once per process and file version).

    Raises
    ------
    ValueError
        If ``name`` is not a known data file.
    ChecksumError
        If the file found or downloaded has the wrong SHA-256 sum.
    DataUnavailableError
        If the file is absent and downloading is off or fails; the message
        says what to download, from where and where to put it.

    Examples
    --------
    >>> fetch("stanford_bunny/data/bun.conf").name  # doctest: +SKIP
    'bun.conf'
    """
    name = str(PurePosixPath(str(name).replace("\\", "/").lstrip("./")))
    if name not in REMOTE_FILES or name not in _checksums():
        known = ", ".join(sorted(set(REMOTE_FILES) & set(_checksums())))
        raise ValueError(f"unknown data file {name!r}; known files: {known}")
    folder = data_dir()
    if folder is not None and (folder / name).is_file():
        _verify(folder / name, name)
        return folder / name
    cached = cache_dir() / name
    if cached.is_file():
        _verify(cached, name)
        return cached
    if not download:
        raise DataUnavailableError(_instructions(name, "downloading is switched off"))
    if _inside(cache_dir(), folder):
        raise DataUnavailableError(_instructions(
            name, f"the cache folder {cache_dir()} lies inside SURFREC_DATA, which is never written to"))
    _download(name)
    return cached


def _download(name):
    """Download the file (or the archive holding it) into the cache and verify it."""
    source, remote, member = REMOTE_FILES[name]
    url, cache = _url(name), cache_dir()
    try:
        cache.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise DataUnavailableError(_instructions(name, f"cannot create the cache folder ({error})")) from None
    temporary = cache / f".download-{secrets.token_hex(4)}.part"
    # stdout, not stderr: the book build treats any stderr output of a cell as an error.
    print(f"surfrec_edu: downloading {url} (once) into {cache} ...", file=sys.stdout, flush=True)
    try:
        try:
            with urllib.request.urlopen(url, timeout=DOWNLOAD_TIMEOUT) as response, \
                    open(temporary, "wb") as out:
                shutil.copyfileobj(response, out, 1 << 20)
        except (urllib.error.URLError, http.client.HTTPException, OSError, ValueError) as error:
            reason = getattr(error, "reason", None) or error
            raise DataUnavailableError(_instructions(name, f"downloading {url} failed ({reason})")) from None
        if member is None:
            _install(temporary, cache / name, name)
        else:
            _extract(temporary, source, remote, name)
    finally:
        temporary.unlink(missing_ok=True)


def _install(temporary, target, name):
    """Check the checksum of a downloaded file, then move it into place atomically."""
    expected, actual = _checksums()[name], _sha256(temporary)
    if actual != expected:
        raise ChecksumError(
            f"the download of {name} from {_url(name)} has SHA-256 {actual}, expected {expected}: "
            "the server sent a damaged file or a different version; nothing was saved"
        )
    target.parent.mkdir(parents=True, exist_ok=True)
    os.replace(temporary, target)


def _extract(archive, source, remote, name):
    """Extract the archive's known files (only those) into the cache, checking each."""
    wanted = {member: path for path, (s, r, member) in REMOTE_FILES.items()
              if s == source and r == remote and path in _checksums()}
    cache = cache_dir()
    found = set()
    try:
        with tarfile.open(archive, "r:*") as tar:
            for info in tar:
                # Member names are only looked up, never used as paths: a
                # member called "../x" or "/etc/x" cannot write anywhere.
                member = info.name[2:] if info.name.startswith("./") else info.name
                path = wanted.get(member)
                if path is None or not info.isfile():
                    continue
                target = cache / path
                target.parent.mkdir(parents=True, exist_ok=True)
                temporary = target.parent / f".{target.name}.{secrets.token_hex(4)}.part"
                try:
                    with tar.extractfile(info) as data, open(temporary, "wb") as out:
                        shutil.copyfileobj(data, out, 1 << 20)
                    _install(temporary, target, path)
                finally:
                    temporary.unlink(missing_ok=True)
                found.add(path)
    except (tarfile.TarError, EOFError, OSError) as error:
        if isinstance(error, (ChecksumError, DataUnavailableError)):
            raise
        raise DataUnavailableError(_instructions(
            name, f"the archive {_url(name)} could not be read or extracted ({error})")) from None
    if name not in found:
        raise DataUnavailableError(_instructions(
            name, f"the archive {_url(name)} has no member {REMOTE_FILES[name][2]}"))
