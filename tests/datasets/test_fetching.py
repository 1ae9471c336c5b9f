"""Tests of surfrec_edu.datasets.fetching: data folder, cache, download (a local HTTP server), checksums."""

import functools
import http.server
import io as stdio
import shutil
import socket
import tarfile
import threading
from pathlib import Path

import pytest

from surfrec_edu import datasets as ds

from datafiles import data_file


class QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture
def server(tmp_path):
    """A local HTTP server over tmp_path/www; yields (folder, base URL)."""
    root = tmp_path / "www"
    root.mkdir()
    httpd = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(QuietHandler, directory=str(root)))
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield root, f"http://127.0.0.1:{httpd.server_address[1]}/"
    httpd.shutdown()
    httpd.server_close()
    thread.join()


@pytest.fixture
def fresh(tmp_path, monkeypatch):
    """An empty SURFREC_DATA and an empty cache; yields (data folder, cache folder)."""
    data, cache = tmp_path / "data", tmp_path / "cache"
    data.mkdir()
    monkeypatch.setenv("SURFREC_DATA", str(data))
    monkeypatch.setenv("SURFREC_CACHE", str(cache))
    return data, cache


def add_bytes(tar, name, payload):
    info = tarfile.TarInfo(name)
    info.size = len(payload)
    tar.addfile(info, stdio.BytesIO(payload))


def build_bunny_archive(path, *, corrupt=False, extra=()):
    """bunny.tar.gz as Stanford lays it out (bunny/...), with two of the shared files."""
    with tarfile.open(path, "w:gz", compresslevel=1) as tar:
        for relative in ("reconstruction/bun_zipper.ply", "data/bun.conf"):
            payload = data_file(f"stanford_bunny/{relative}").read_bytes()
            if corrupt and relative.endswith(".ply"):
                payload = payload.replace(b"0.0", b"0.1", 1)
            add_bytes(tar, f"bunny/{relative}", payload)
        for member in extra:
            tar.addfile(member[0], member[1])


def test_download_checksum_and_load(server, fresh, monkeypatch, capsys):
    root, url = server
    data, cache = fresh
    build_bunny_archive(root / "bunny.tar.gz")
    (root / "common" / "data").mkdir(parents=True)  # raw files, as on raw.githubusercontent.com
    shutil.copy(data_file("common-3d-test-models/fandisk.obj"), root / "common" / "data" / "fandisk.obj")
    monkeypatch.setitem(ds.BASE_URLS, "stanford", url)
    monkeypatch.setitem(ds.BASE_URLS, "common-3d-test-models", url + "common/")

    points, (vertices, faces) = ds.load_bunny()
    assert points.shape == (35947, 3) and faces.shape == (69451, 3)
    target = cache / "stanford_bunny" / "reconstruction" / "bun_zipper.ply"
    assert target.is_file() and (cache / "stanford_bunny" / "data" / "bun.conf").is_file()
    assert ds.fetch("stanford_bunny/reconstruction/bun_zipper.ply") == target
    assert "downloading" in capsys.readouterr().out  # stdout: a notebook cell must not write stderr

    vertices, faces = ds.load_model("fandisk")
    assert vertices.shape == (6475, 3)
    assert (cache / "common-3d-test-models" / "fandisk.obj").is_file()
    assert list(data.iterdir()) == []  # nothing is ever written under SURFREC_DATA
    assert not [p for p in cache.rglob("*") if p.name.endswith(".part")]  # no leftovers

    (root / "bunny.tar.gz").unlink()  # from now on the cache answers, not the server
    assert ds.load_bunny().points.shape == (35947, 3)


def test_corrupted_download_is_rejected(server, fresh, monkeypatch):
    root, url = server
    _, cache = fresh
    build_bunny_archive(root / "bunny.tar.gz", corrupt=True)
    monkeypatch.setitem(ds.BASE_URLS, "stanford", url)
    with pytest.raises(ds.ChecksumError, match="bun_zipper.ply .*SHA-256 .*nothing was saved"):
        ds.load_bunny()
    assert not (cache / "stanford_bunny" / "reconstruction" / "bun_zipper.ply").exists()
    assert not [p for p in cache.rglob("*") if p.is_file() and p.suffix != ".conf"]


def test_corrupted_local_files_are_rejected(fresh):
    data, cache = fresh
    target = data / "stanford_bunny" / "data" / "bun.conf"
    target.parent.mkdir(parents=True)
    target.write_bytes(data_file("stanford_bunny/data/bun.conf").read_bytes().replace(b"bun000", b"bun001"))
    with pytest.raises(ds.ChecksumError, match="bun.conf: SHA-256 .* does not match"):
        ds.fetch("stanford_bunny/data/bun.conf")
    cached = cache / "powercrust_samples" / "knot.pts"
    cached.parent.mkdir(parents=True)
    cached.write_text("0 0 0\n")
    with pytest.raises(ds.ChecksumError, match="delete it"):
        ds.load_powercrust_sample("knot")


def test_archive_members_cannot_escape_the_cache(server, fresh, monkeypatch, tmp_path):
    root, url = server
    _, cache = fresh
    escape = tarfile.TarInfo("../escaped.txt")
    escape.size = 3
    absolute = tarfile.TarInfo(str(tmp_path / "absolute.txt"))
    absolute.size = 3
    link = tarfile.TarInfo("bunny/reconstruction/bun_zipper_res4.ply")
    link.type, link.linkname = tarfile.SYMTYPE, "/etc/passwd"
    build_bunny_archive(root / "bunny.tar.gz", extra=[(escape, stdio.BytesIO(b"bad")),
                                                      (absolute, stdio.BytesIO(b"bad")),
                                                      (link, None)])
    monkeypatch.setitem(ds.BASE_URLS, "stanford", url)
    assert ds.fetch("stanford_bunny/data/bun.conf").is_file()
    assert not (cache.parent / "escaped.txt").exists() and not (tmp_path / "absolute.txt").exists()
    assert not (cache / "stanford_bunny" / "reconstruction" / "bun_zipper_res4.ply").exists()
    with pytest.raises(ds.DataUnavailableError, match="has no member bunny/reconstruction/bun_zipper_res4"):
        ds.fetch("stanford_bunny/reconstruction/bun_zipper_res4.ply")


def closed_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_offline_error_says_what_to_do(fresh, monkeypatch):
    _, cache = fresh
    monkeypatch.setitem(ds.BASE_URLS, "stanford", f"http://127.0.0.1:{closed_port()}/pub/")
    with pytest.raises(ds.DataUnavailableError) as caught:
        ds.load_bunny_scans()
    message = str(caught.value)
    assert isinstance(caught.value, FileNotFoundError)
    assert "stanford_bunny/data/bun.conf is not available" in message
    assert "/pub/bunny.tar.gz" in message and "extract its member bunny/data/bun.conf" in message
    assert str(cache / "stanford_bunny" / "data" / "bun.conf") in message
    assert "set the environment variable SURFREC_DATA" in message
    assert not [p for p in cache.rglob("*") if p.is_file()]
    with pytest.raises(ds.DataUnavailableError, match="downloading is switched off"):
        ds.fetch("powercrust_samples/knot.pts", download=False)


def test_cache_inside_the_data_folder_is_refused(fresh, monkeypatch):
    data, _ = fresh
    monkeypatch.setenv("SURFREC_CACHE", str(data / "cache"))
    with pytest.raises(ds.DataUnavailableError, match="inside SURFREC_DATA"):
        ds.fetch("powercrust_samples/knot.pts")
    assert list(data.iterdir()) == []


def test_cache_dir_default(monkeypatch, tmp_path):
    monkeypatch.delenv("SURFREC_CACHE", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert ds.cache_dir() == tmp_path / "surfrec_edu"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert ds.cache_dir() == Path.home() / ".cache" / "surfrec_edu"
    monkeypatch.delenv("SURFREC_DATA", raising=False)
    assert ds.data_dir() is None
