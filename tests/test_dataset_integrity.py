"""A label dataset's integrity: observations.h5's per-config checksums (damage is found by
`vglb dataset info` and rebuilt by the same `vglb collect`), and a full disk while collecting
(one error line naming the file, and the same command resuming to the same dataset)."""
import errno
import os
import shutil
import sqlite3
import subprocess
import sys

import h5py
import numpy as np
import pytest

from test_labels import BEHAVIORS, _copy, _same_as_reference, reference, run_collect, unfinished  # noqa: F401 (fixtures)
from vglb.cli import main
from vglb.labels import collect as lc
from vglb.labels import dataset as ds
from vglb.labels.dataset import LabelDataset, info

CLI = ["collect", "--task", "grasp", "--split", "test", "--repeats", "2", "--limit", "3", "--behaviors",
       ",".join(BEHAVIORS), "--workers", "1"]  # run_collect's job (test_labels.SMALL) on the command line


def _ids(out):
    return ds.read_manifest(out)["config_ids"]


def _flip_inside_chunk(path, key, row):
    """Flip one byte in the middle of the stored (compressed) chunk of row `row` of dataset `key`."""
    with h5py.File(path, "r") as h5:
        d = h5[key]
        chunk = d.id.get_chunk_info_by_coord((row,) + (0,) * (d.ndim - 1))
        assert chunk.size > 100 and chunk.byte_offset > 0
    at = chunk.byte_offset + chunk.size // 2
    with open(path, "r+b") as f:
        f.seek(at)
        byte = f.read(1)[0]
        f.seek(at)
        f.write(bytes([byte ^ 0xFF]))


def _error_line(stderr):
    """The one line a failed command printed: nothing else but its progress bar, no traceback."""
    lines = [line for line in stderr.splitlines() if line.strip() and "pair/s" not in line]
    assert len(lines) == 1 and lines[0].startswith("vglb: error: "), stderr[-3000:]
    return lines[0]


def _one_error_line(capsys):
    return _error_line(capsys.readouterr().err)


def _no_temp_files(out):
    names = [p.name for p in out.iterdir()]
    if (out / "shards").is_dir():
        names += [p.name for p in (out / "shards").iterdir()]
    return not [n for n in names if ds._TEMP.fullmatch(n) or ds._SHARD_TEMP.fullmatch(n)]


# -- checksums ------------------------------------------------------------------------------------

def test_flipped_byte_in_an_observation_chunk_is_reported_then_rebuilt(reference, tmp_path, capsys):
    out = _copy(reference, tmp_path / "ds")
    ids = _ids(out)
    _flip_inside_chunk(out / "observations.h5", "rgb", 1)
    ds.load_labels(out)  # the cheap check (opens, lengths, ids) does not see it: the flip is in the data
    assert main(["dataset", "info", str(out)]) == 2
    err = _one_error_line(capsys)
    assert f"{out} is damaged: its observations.h5 cannot be read at config {ids[1]}" in err and "rgb" in err
    assert "run the same 'vglb collect' again" in err
    data = LabelDataset(out)  # cheap to open; reading the damaged config names the file and the config
    assert data[0]["rgb"].shape == (5, 128, 128, 3)
    with pytest.raises(ds.DamagedDataset, match=f"{out} is damaged: its observations.h5 cannot be read at config "
                                                f"{ids[1]}"):
        data[1]
    data._file().close()
    assert not ds.intact(out)
    run_collect(out)  # the resumed collection finds it and observes the configs again
    assert "building it again" in capsys.readouterr().err
    _same_as_reference(out, reference)  # every array (and the checksums) as the original
    assert info(out)["observations"] == {"rendered": True, "checksums": "sha256"} and ds.intact(out)


def test_changed_observation_that_still_reads_fails_its_checksum(reference, tmp_path, capsys):
    out = _copy(reference, tmp_path / "ds")
    ids = _ids(out)
    with h5py.File(out / "observations.h5", "r+") as h5:  # a valid chunk holding other values
        depth = h5["depth"][2]
        depth[0, 64, 64] += 0.25
        h5["depth"][2] = depth
    assert main(["dataset", "info", str(out)]) == 2
    err = _one_error_line(capsys)
    assert f"{out} is damaged: its observations.h5 fails its checksum at config {ids[2]} (row 2 of 3, depth)" in err
    run_collect(out)
    _same_as_reference(out, reference)


def test_observations_without_checksums_are_read_and_info_says_so(reference, tmp_path, capsys):
    out = _copy(reference, tmp_path / "ds")
    with h5py.File(out / "observations.h5", "r+") as h5:  # as written before the checksums
        del h5["sha256"]
    assert info(out)["observations"] == {"rendered": True, "checksums": "none"}
    assert main(["dataset", "info", str(out)]) == 0
    assert "has no checksums" in capsys.readouterr().out
    with h5py.File(reference / "observations.h5") as h5:
        assert np.array_equal(LabelDataset(out)[2]["depth"], h5["depth"][2])
    before = (out / "observations.h5").read_bytes()
    run_collect(out)  # intact: nothing is rebuilt
    assert "building" not in capsys.readouterr().err and (out / "observations.h5").read_bytes() == before
    _flip_inside_chunk(out / "observations.h5", "mask", 0)  # unreadable chunks are still found
    assert main(["dataset", "info", str(out)]) == 2
    assert f"cannot be read at config {_ids(out)[0]}" in _one_error_line(capsys)


# -- a full disk, simulated -------------------------------------------------------------------------

def _fail_fsync_of(monkeypatch, marker):
    """fsync of a file whose name contains `marker` says the disk is full (as NFS or a delayed
    allocation do)."""
    real = os.fsync

    def fsync(fd):
        if marker in os.readlink(f"/proc/self/fd/{fd}"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd)

    monkeypatch.setattr(os, "fsync", fsync)


def _fail_h5_writes_after(monkeypatch, n):
    """The disk fills up after n writes into observations.h5's temporary file."""
    real, count = os.pwrite, [0]

    def pwrite(fd, data, offset):
        if ".observations.h5." in os.readlink(f"/proc/self/fd/{fd}"):
            count[0] += 1
            if count[0] > n:
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd, data, offset)

    monkeypatch.setattr(os, "pwrite", pwrite)


def _fail_h5_open(monkeypatch):
    real = h5py.File

    def File(name, mode="r", *a, **kw):
        if mode == "w" and not hasattr(name, "getbuffer"):  # not the in-memory size estimate
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(name, mode, *a, **kw)

    monkeypatch.setattr(h5py, "File", File)


def _fill_journal(monkeypatch):
    """SQLite's own 'database or disk is full' (SQLITE_FULL): the journal may not grow."""
    real = sqlite3.connect

    def connect(path, *a, **kw):
        db = real(path, *a, **kw)
        if str(path).endswith("journal.sqlite"):  # (a new one) room for the empty tables and 2 of 9 rows
            db.execute("PRAGMA page_size = 512")
            db.execute("PRAGMA max_page_count = 6")
        return db

    monkeypatch.setattr(lc.sqlite3, "connect", connect)


FULL = {  # what fills the disk, where collecting starts from, the file the error names
    "shard": (lambda mp: _fail_fsync_of(mp, ".npz."), "empty", "shards/"),
    "journal": (_fill_journal, "empty", "journal.sqlite"),
    "observations.h5 (writing)": (lambda mp: _fail_h5_writes_after(mp, 5), "unfinished", "observations.h5"),
    "observations.h5 (fsync)": (lambda mp: _fail_fsync_of(mp, ".observations.h5."), "unfinished", "observations.h5"),
    "observations.h5 (open)": (_fail_h5_open, "unfinished", "observations.h5"),
    "labels.parquet": (lambda mp: _fail_fsync_of(mp, ".labels.parquet."), "unfinished", "labels.parquet"),
    "manifest.json": (lambda mp: _fail_fsync_of(mp, ".manifest.json."), "unfinished", "manifest.json"),
}


@pytest.mark.parametrize("where", list(FULL))
def test_full_disk_is_one_line_naming_the_file_and_the_same_command_resumes(where, reference, unfinished, tmp_path,
                                                                             capsys):
    fill, start, name = FULL[where]
    out = tmp_path / "ds"
    if start == "unfinished":
        _copy(unfinished, out)
    with pytest.MonkeyPatch.context() as mp:
        fill(mp)
        assert main(CLI + ["--out", str(out)]) == 2
    err = _one_error_line(capsys)
    assert f"could not write {out}/{name}" in err and "no space left on device" in err
    assert "run the same command again once there is space" in err
    assert _no_temp_files(out) and not ds.read_manifest(out)["finalised"]
    if start == "unfinished":  # the finished work is kept: only finalise is left to do
        assert sorted((out / "shards").glob("*.npz")) and not ds.damaged_shards(out, _ids(out))
    assert main(CLI + ["--out", str(out)]) == 0  # space again
    _same_as_reference(out, reference)


# -- a full disk, real ----------------------------------------------------------------------------

def _mount_tmpfs(where, kib):
    where.mkdir()
    try:
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={kib}k", "tmpfs", str(where)],
                              capture_output=True, text=True)
    except OSError as err:
        pytest.skip(f"cannot mount a tmpfs here ({err})")
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here ({done.stderr.strip()})")


def _remount(where, kib):
    subprocess.run(["mount", "-o", f"remount,size={kib}k", str(where)], check=True)


def _used_kib(path):
    return sum(-(-p.stat().st_size // 4096) * 4 for p in path.rglob("*") if p.is_file()) + 16


NO_SPACE_CHECK = "import sys; from vglb.labels import dataset; dataset._check_space = lambda *a: None; " \
                 "from vglb.cli import main; sys.exit(main(sys.argv[1:]))"


def _cli(out, *python):
    return subprocess.run([sys.executable, *(python or ("-m", "vglb.cli")), *CLI, "--out", str(out)],
                          capture_output=True, text=True, env={**os.environ, "TQDM_DISABLE": "1"})


def test_full_tmpfs_while_finalising_is_one_line_and_resumes(reference, unfinished, tmp_path):
    disk = tmp_path / "disk"
    h5_kib = (reference / "observations.h5").stat().st_size // 1024
    assert h5_kib > 60
    _mount_tmpfs(disk, _used_kib(unfinished) + h5_kib // 3)  # the shards fit, observations.h5 does not
    try:
        out = disk / "ds"
        shutil.copytree(unfinished, out)
        refused = _cli(out)  # found before writing: too little space for observations.h5
        assert refused.returncode == 2
        assert f"could not write {out}/observations.h5: it needs about" in _error_line(refused.stderr)
        full = _cli(out, "-c", NO_SPACE_CHECK)  # HDF5 itself hits the full disk: no crash
        assert full.returncode == 2, (full.returncode, full.stderr[-2000:])
        line = _error_line(full.stderr)
        assert f"could not write {out}/observations.h5: no space left on device" in line
        assert "run the same command again once there is space" in line
        assert _no_temp_files(out) and not ds.damaged_shards(out, _ids(out))
        _remount(disk, _used_kib(unfinished) + 4 * h5_kib)
        again = _cli(out)
        assert again.returncode == 0, again.stderr[-2000:]
        _same_as_reference(out, reference)
    finally:
        subprocess.run(["umount", str(disk)])


def test_full_tmpfs_while_observing_is_one_line_and_resumes(reference, tmp_path):
    disk = tmp_path / "disk"
    _mount_tmpfs(disk, 400)  # less than one observation shard (900 kB)
    try:
        out = disk / "ds"
        full = _cli(out)
        assert full.returncode == 2, full.stderr[-2000:]
        line = _error_line(full.stderr)
        assert f"could not write {out}/shards/" in line and "no space left on device" in line
        _remount(disk, 8192)
        again = _cli(out)
        assert again.returncode == 0, again.stderr[-2000:]
        _same_as_reference(out, reference)
    finally:
        subprocess.run(["umount", str(disk)])
