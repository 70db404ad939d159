"""The label dataset: a documented, versioned directory that a PyTorch dataset reads directly.

Layout of a dataset directory (schema version 2; version 1, without the last two label
columns, is still read):

    manifest.json      format "vglb-labels", schema_version, task, split, repeats,
                       early_stop_failures, state_source, image_size, extra_views, early_end,
                       behaviors [{name, params}], config_ids (the order of every table),
                       finalised (true once the files below are complete)
    configs.jsonl      one Config per line (vglb.objects.catalogue.Config.to_dict), in order
    labels.parquet     one row per (config, behavior): config_id, behavior, successes,
                       rollouts, success_rate, reasons (list of str), seeds (list of int),
                       steps (control steps run), physics (JSON: per rollout, the hand's
                       extremes, vglb.sim.physics.PhysicsRecord, and for transport the fraction of
                       the portion on the plate, "transferred"), artefacts (successes beyond the
                       Franka Hand's limits: PhysicsRecord.artefact). A pair labelled by supplement
                       F.3's heuristics (`vglb collect --heuristics`) has no rollouts and the
                       single reason "inferred:<why>" (vglb.labels.heuristics)
    observations.h5    per config, at reset: rgb [N,V,H,W,3] uint8, depth [N,V,H,W] float32 (m,
                       0 = no hit), mask [N,V,H,W] uint8 (0 background, 1 object, 2 robot,
                       3 table), K [N,V,3,3], extrinsics [N,V,4,4] (camera-to-world, OpenCV),
                       box [N,2,3] (world-aligned lo, hi), pose [N,7] (position, quat wxyz),
                       goal [N,3], views [N] (JSON of the camera Views), config_id [N],
                       sha256 [N,A,32] uint8: per config, the SHA-256 of the bytes of its row of
                       each of the A datasets its attribute "of" lists (all of the above; a file
                       written before it has none and is still read, `info` saying so)
    journal.sqlite     the collection's journal (resume and audit); shards/ while collecting
    (the directory itself is flock'ed by the collection running in it, if any; a collect.lock
    file beside these is an older vglb's lock, ignored)

A label table is a finalised dataset without observations.h5 (nor journal): the outcomes
alone, as committed under the repository's labels/ folder (labels/README.md). Its labels read
as any dataset's; `vglb dataset observe DIR` (vglb.labels.collect.observe) renders its
observations from its configs and views, deterministically and without a rollout, and then
it is a whole dataset again.

success_rate = successes / repeats: with the early stop (no rollout after the second failure)
the rollouts not run count as failures, as in the paper. A success label is success_rate >=
0.8 (as in the paper's code), i.e. 4 or 5 of 5 rollouts.
"""
from __future__ import annotations

import errno
import hashlib
import json
import os
import re
import shutil
import signal
import sqlite3
import sys
import threading
from collections import Counter
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from vglb.errors import VglbError
from vglb.objects.catalogue import catalogue
from vglb.paths import atomic_path, output_lock
from vglb.world import WORLD_VERSION

FORMAT = "vglb-labels"
SCHEMA_VERSION = 2
READABLE_VERSIONS = (1, 2)  # 1: before the per-rollout physics (no physics, artefacts columns)
COLUMNS = ("config_id", "behavior", "successes", "rollouts", "success_rate", "reasons", "seeds", "steps", "physics",
           "artefacts")
MANIFEST, CONFIGS, LABELS, OBSERVATIONS = "manifest.json", "configs.jsonl", "labels.parquet", "observations.h5"
JOURNAL, SHARDS, OLD_LOCK = "journal.sqlite", "shards", "collect.lock"
SUCCESS_THRESHOLD = 0.8
# Fields that must agree for a second run to continue a collection.
_IDENTITY = ("format", "schema_version", "world", "task", "split", "repeats", "early_stop_failures",
             "state_source", "image_size", "extra_views", "behaviors", "config_ids")
# What an observation shard (shards/<config_id>.npz) and observations.h5 hold.
VIEW_ARRAYS = ("rgb", "depth", "mask", "K", "extrinsics")  # per view, stacked over the views
SHARD_KEYS = VIEW_ARRAYS + ("box", "pose", "goal", "views")
# The numeric datasets of observations.h5, with their dtypes, and what its checksums cover.
OBS_DTYPES = {"rgb": np.uint8, "depth": np.float32, "mask": np.uint8, "K": np.float64, "extrinsics": np.float64,
              "box": np.float64, "pose": np.float64, "goal": np.float64}
CHECKSUMS = "sha256"
CHECKED = tuple(OBS_DTYPES) + ("views", "config_id")
# atomic_path's temporary files (.NAME.XXXXXXXX.SUFFIX) of the dataset's own files: left by a kill.
_TEMP = re.compile("|".join(re.escape(f".{n}.") + "[a-z0-9_]+" + re.escape(Path(n).suffix)
                            for n in (MANIFEST, CONFIGS, LABELS, OBSERVATIONS)))
_SHARD_TEMP = re.compile(r"\.[0-9a-f]+\.npz\.[a-z0-9_]+\.npz")


def new_manifest(task, split, repeats, behaviors, config_ids, source, extra_views, image_size, early_stop,
                 early_end: bool = False) -> dict:
    """`behaviors`: [{"name", "params"}] in label order. `early_end`: rollouts stopped once they
    could no longer succeed (the same labels; not part of the identity, so either mode resumes)."""
    return {"format": FORMAT, "schema_version": SCHEMA_VERSION, "world": WORLD_VERSION, "task": task, "split": split,
            "repeats": repeats, "early_stop_failures": early_stop, "state_source": source,
            "image_size": image_size, "extra_views": extra_views, "early_end": bool(early_end),
            "behaviors": list(behaviors),
            "config_ids": list(config_ids), "finalised": False}


def read_manifest(path: Path) -> dict:
    path = Path(path)
    if not path.exists():
        raise VglbError(f"{path} does not exist: give a label dataset directory (made by 'vglb collect')")
    if not path.is_dir():
        raise VglbError(f"{path} is a file, not a label dataset directory (made by 'vglb collect')")
    f = path / MANIFEST
    if not f.is_file():
        what = "it is empty" if not any(path.iterdir()) else f"no {MANIFEST}"
        raise VglbError(f"{path} is not a vglb label dataset ({what})")
    try:
        m = json.loads(f.read_text())
    except (OSError, ValueError) as err:
        raise VglbError(f"{f} is corrupted ({err}); nothing was changed") from err
    if not isinstance(m, dict) or m.get("format") != FORMAT:
        raise VglbError(f"{path} is not a vglb label dataset ({MANIFEST} is not of format {FORMAT!r})")
    if m.get("schema_version") not in READABLE_VERSIONS:
        raise VglbError(f"{path} has schema version {m.get('schema_version')}; this vglb reads "
                        f"{', '.join(map(str, READABLE_VERSIONS))}")
    missing = [k for k in _IDENTITY if k not in m]
    if (missing or not isinstance(m["config_ids"], list) or not isinstance(m["behaviors"], list)
            or not all(isinstance(b, dict) and "name" in b for b in m["behaviors"])):
        raise VglbError(f"{f} is corrupted (missing or malformed: {', '.join(missing) or 'config_ids or behaviors'}); "
                        "nothing was changed")
    return m


def prepare_dir(out: Path, manifest: dict, configs: list | None = None) -> None:
    """Start a new collection in `out`, or check that `out` holds this same one (and rewrite its
    configs.jsonl, which the catalogue, or the given `configs`, determine, if that is missing or
    unreadable)."""
    if out.exists() and not out.is_dir():
        raise VglbError(f"{out} exists and is not a directory")
    entries = {p.name for p in out.iterdir()} if out.is_dir() else set()
    entries = {n for n in entries if n != OLD_LOCK and not _TEMP.fullmatch(n)}  # a killed start's leftovers
    # A start killed between configs.jsonl and manifest.json left only the configs it wrote.
    if entries and not (entries == {CONFIGS} and _read_text(out / CONFIGS) == _configs_text(manifest, configs)):
        old = read_manifest(out)  # refuses foreign or corrupted directories
        diff = [k for k in _IDENTITY if old.get(k) != manifest.get(k)]
        if diff:
            raise VglbError(f"{out} holds a different collection (differs in: {', '.join(diff)}); "
                            "use another --out, or remove it to start over")
        try:
            read_configs(out, old)
        except VglbError:
            _atomic_text(out / CONFIGS, _configs_text(manifest, configs))
            print(f"vglb: rewrote {out / CONFIGS} (it was missing or unreadable)", file=sys.stderr)
        return
    with writing(out):
        out.mkdir(parents=True, exist_ok=True)
    _atomic_text(out / CONFIGS, _configs_text(manifest, configs))
    _atomic_text(out / MANIFEST, json.dumps(manifest, indent=1))


def _configs_text(manifest: dict, configs: list | None = None) -> str:
    by_id = {c.id: c for c in (catalogue(manifest["task"], manifest["split"]) if configs is None else configs)}
    return "".join(json.dumps(by_id[i].to_dict()) + "\n" for i in manifest["config_ids"])


def _read_text(path: Path) -> str | None:
    try:
        return path.read_text()
    except (OSError, ValueError):
        return None


def read_configs(out: Path, manifest: dict) -> list[dict]:
    """The configs of configs.jsonl, checked against the manifest's config ids."""
    f = Path(out) / CONFIGS
    if not f.is_file():
        raise VglbError(f"{f} is missing; run the same 'vglb collect' again to rewrite it")
    try:
        configs = [json.loads(line) for line in f.read_text().splitlines()]
        ok = ([c.get("id") for c in configs] == manifest["config_ids"]
              and all(isinstance(c.get("category"), str) for c in configs))
    except (OSError, ValueError, AttributeError):
        ok = False
    if not ok:
        raise VglbError(f"{f} is unreadable or does not list this dataset's configs; "
                        "run the same 'vglb collect' again to rewrite it")
    return configs


def collection_lock(out: Path):
    """Hold `out`'s lock for the duration of a collection: a second one is refused (vglb.paths.output_lock)."""
    return output_lock(out, "collection")


def remove_temps(out: Path) -> list[Path]:
    """Remove the temporary files that a killed write of the dataset's files (or shards) left.
    Call it holding the collection lock: another collection's are not stray."""
    stray = [p for p in out.iterdir() if _TEMP.fullmatch(p.name)]
    if (out / SHARDS).is_dir():
        stray += [p for p in (out / SHARDS).iterdir() if _SHARD_TEMP.fullmatch(p.name)]
    for p in stray:
        p.unlink(missing_ok=True)
    return stray


def is_finalised(out: Path) -> bool:
    return bool(read_manifest(out).get("finalised"))


def _atomic_text(path: Path, text: str) -> None:
    with writing(path), atomic_path(path) as tmp:
        with open(tmp, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())


def write_failed(path: Path, err: BaseException) -> VglbError:
    """The one-line error for a file of a collection that could not be written (a full disk, or
    another refusal of the file system): what is done is kept, the same command resumes."""
    code = getattr(err, "errno", None)
    if code is None and isinstance(err, sqlite3.Error):
        code = {sqlite3.SQLITE_FULL: errno.ENOSPC}.get(getattr(err, "sqlite_errorcode", 0) & 0xFF)
    if code == errno.ENOSPC:
        return VglbError(f"could not write {path}: no space left on device; what was collected so far is kept: "
                         "run the same command again once there is space to resume")
    why = getattr(err, "strerror", None) or " ".join(str(err).split()) or type(err).__name__
    return VglbError(f"could not write {path}: {why}; what was collected so far is kept: "
                     "run the same command again once it can be written to resume")


@contextmanager
def writing(path: Path):
    """Turn an OSError of writing `path` (ENOSPC above all) into write_failed's one line."""
    try:
        yield
    except OSError as err:
        raise write_failed(path, err) from err


def journal_damaged(path: Path, err) -> VglbError:
    return VglbError(f"{path} is not a readable journal ({err}), so this collection's record is lost; "
                     f"delete {path.parent} and collect again")


def _journal_rows(out: Path, repeats: int) -> list[dict]:
    path = out / JOURNAL
    if not path.exists():
        return []
    try:
        db = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        try:
            has_physics = "physics" in {c[1] for c in db.execute("PRAGMA table_info(pairs)")}  # schema 2
            rows = db.execute("SELECT config_id, behavior, successes, rollouts, reasons, seeds, steps"
                              + (", physics, artefacts" if has_physics else "") + " FROM pairs").fetchall()
        finally:
            db.close()
        return [{"config_id": r[0], "behavior": r[1], "successes": r[2], "rollouts": r[3],
                 "success_rate": r[2] / repeats, "reasons": json.loads(r[4]), "seeds": json.loads(r[5]),
                 "steps": r[6], **({"physics": r[7], "artefacts": r[8]} if has_physics else {})} for r in rows]
    except (sqlite3.Error, ValueError, TypeError) as err:
        raise journal_damaged(path, err) from err


def read_shard(path: Path) -> dict:
    """Every array of one observation shard, or a VglbError if it is missing or unreadable."""
    try:
        with np.load(path) as z:
            return {k: z[k] for k in SHARD_KEYS}
    except Exception as err:  # zipfile.BadZipFile, EOFError, OSError, KeyError, ValueError, zlib.error...
        raise VglbError(f"observation shard {path} is unreadable ({type(err).__name__}: {err}); "
                        "run the same 'vglb collect' again to observe its config again") from err


def damaged_shards(out: Path, config_ids) -> list[str]:
    """The configs among config_ids whose shard is missing, unreadable, or shaped unlike the rest."""
    shapes, bad = {}, []
    for i in config_ids:
        try:
            shapes[i] = tuple(a.shape for a in read_shard(out / SHARDS / f"{i}.npz").values())
        except VglbError:
            bad.append(i)
    if shapes:
        usual = Counter(shapes.values()).most_common(1)[0][0]
        bad += [i for i, s in shapes.items() if s != usual]
    return [i for i in config_ids if i in set(bad)]


def finalise(out: Path) -> bool:
    """Write labels.parquet and observations.h5 once every pair and observation is in."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    m = read_manifest(out)
    if m.get("finalised"):
        return True
    rows = _journal_rows(out, m["repeats"])
    ids, names = m["config_ids"], [b["name"] for b in m["behaviors"]]
    if len(rows) != len(ids) * len(names):
        return False
    shards = out / SHARDS
    if not all((shards / f"{i}.npz").exists() for i in ids):
        return False
    order = {(i, n): k for k, (i, n) in enumerate((i, n) for i in ids for n in names)}
    rows.sort(key=lambda r: order[(r["config_id"], r["behavior"])])
    table = pa.table({k: [r[k] for r in rows] for k in COLUMNS})
    # The observations first: a damaged shard stops finalise before any dataset file is written.
    write_observations(out, ids)
    with writing(out / LABELS), atomic_path(out / LABELS) as tmp:
        pq.write_table(table, tmp, compression="zstd")  # committed as a label table: small
        _fsync(tmp)
    m["finalised"] = True
    _atomic_text(out / MANIFEST, json.dumps(m, indent=1))
    shutil.rmtree(shards, ignore_errors=True)
    return True


def write_observations(out: Path, ids: list) -> None:
    """observations.h5 of `out` from its shards/ (one per config of `ids`), written atomically."""
    shards = out / SHARDS
    _check_space(out, shards, ids)
    with writing(out / OBSERVATIONS), atomic_path(out / OBSERVATIONS) as tmp:
        _write_observations(tmp, shards, ids, out / OBSERVATIONS)


def is_table(out: Path) -> bool:
    """Whether a finalised dataset is a label table: no observations.h5 and no journal to rebuild them from."""
    return not (Path(out) / OBSERVATIONS).exists() and not (Path(out) / JOURNAL).exists()


def table_without_observations(out: Path) -> VglbError:
    return VglbError(f"{out} is a label table without observations: 'vglb dataset observe {out}' renders them "
                     "from its configs (no rollout is run)")


def _fsync(path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class _GuardedFile:
    """The file h5py writes observations.h5 through (its fileobj driver). HDF5 2.0 crashes the
    process (SIGSEGV) when a file is closed after a failed write, so HDF5 never sees one: the
    first failed write (a full disk) is kept in `error`, and what HDF5 writes after it is held
    in memory (and read back from there), so that the file still closes cleanly; the caller then
    stops writing, discards the file and reports `error`."""

    def __init__(self, fd: int):
        self.fd, self.pos, self.error, self.held = fd, 0, None, []

    def _size(self) -> int:
        return max([os.fstat(self.fd).st_size] + [o + len(b) for o, b in self.held])

    def seek(self, pos: int, whence: int = 0) -> int:
        self.pos = pos if whence == 0 else self.pos + pos if whence == 1 else self._size() + pos
        return self.pos

    def tell(self) -> int:
        return self.pos

    def write(self, data) -> int:
        data = bytes(data)
        if self.error is None:
            try:
                done = 0
                while done < len(data):
                    done += os.pwrite(self.fd, data[done:], self.pos + done)
            except OSError as err:
                self.error = err
        if self.error is not None:
            self.held.append((self.pos, data))
        self.pos += len(data)
        return len(data)

    def readinto(self, buf) -> int:
        view = memoryview(buf).cast("B")
        n = len(view)
        got = os.pread(self.fd, n, self.pos)
        view[:len(got)] = got
        view[len(got):] = bytes(n - len(got))
        for off, data in self.held:  # in the order written: later writes win
            lo, hi = max(off, self.pos), min(off + len(data), self.pos + n)
            if lo < hi:
                view[lo - self.pos:hi - self.pos] = data[lo - off:hi - off]
        self.pos += n
        return n

    def read(self, size: int = -1) -> bytes:
        size = max(self._size() - self.pos, 0) if size is None or size < 0 else size
        buf = bytearray(size)
        self.readinto(buf)
        return bytes(buf)

    def truncate(self, size: int | None = None) -> int:
        size = self.pos if size is None else size
        if self.error is None:
            try:
                os.ftruncate(self.fd, size)
            except OSError as err:
                self.error = err
        return size

    def flush(self) -> None:
        pass


@contextmanager
def _sigint_deferred():
    """Ctrl-C while HDF5 writes would fail a write inside HDF5 (see _GuardedFile): hold it until
    the file is closed. Yields a list that is non-empty once Ctrl-C came."""
    came: list = []
    if threading.current_thread() is not threading.main_thread():
        yield came
        return
    previous = signal.signal(signal.SIGINT, lambda *_: came.append(True))
    try:
        yield came
    finally:
        signal.signal(signal.SIGINT, previous)
    if came:
        raise KeyboardInterrupt


def _create_observations(h5, shapes: dict, n: int) -> dict:
    import h5py

    sets = {key: h5.create_dataset(key, (n,) + shapes[key], dtype=dtype, chunks=(1,) + shapes[key],
                                   compression="gzip", compression_opts=4, shuffle=True)
            for key, dtype in OBS_DTYPES.items()}
    sets["views"] = h5.create_dataset("views", (n,), dtype=h5py.string_dtype())
    sets["config_id"] = h5.create_dataset("config_id", (n,), dtype=h5py.string_dtype())
    sums = h5.create_dataset(CHECKSUMS, (n, len(CHECKED), 32), dtype=np.uint8)
    sums.attrs["of"] = json.dumps(list(CHECKED))
    return {**sets, CHECKSUMS: sums}


def _observation_row(shards: Path, i: str, shapes: dict) -> dict:
    """Config i's row of every dataset of observations.h5, from its shard, as written."""
    z = read_shard(shards / f"{i}.npz")
    if any(z[key].shape != shapes[key] for key in OBS_DTYPES):
        raise VglbError(f"observation shard {shards / f'{i}.npz'} is not shaped like the others; "
                        "run the same 'vglb collect' again to observe its config again")
    row = {key: np.ascontiguousarray(z[key], dtype=dtype) for key, dtype in OBS_DTYPES.items()}
    row["views"], row["config_id"] = str(z["views"]), i
    row[CHECKSUMS] = np.frombuffer(b"".join(_digest(row[key]) for key in CHECKED), np.uint8).reshape(-1, 32)
    return row


def _digest(value) -> bytes:
    """SHA-256 of one config's row of one dataset: a string's UTF-8, an array's bytes."""
    if isinstance(value, str):
        value = value.encode()
    elif not isinstance(value, bytes):
        value = np.ascontiguousarray(value)
    return hashlib.sha256(value).digest()


def _write_observations(tmp, shards: Path, ids: list, name: Path) -> None:
    import h5py

    shapes = {k: a.shape for k, a in read_shard(shards / f"{ids[0]}.npz").items()}
    fd = os.open(tmp, os.O_RDWR)
    try:
        guard = _GuardedFile(fd)
        with _sigint_deferred() as interrupted:
            with h5py.File(guard, "w") as h5:
                sets = _create_observations(h5, shapes, len(ids))
                for k, i in enumerate(ids):
                    if guard.error is not None or interrupted:
                        break
                    for key, value in _observation_row(shards, i, shapes).items():
                        sets[key][k] = value
                h5.attrs["schema_version"] = SCHEMA_VERSION
        if guard.error is not None:
            raise write_failed(name, guard.error) from guard.error
        os.fsync(fd)
    finally:
        os.close(fd)


def _check_space(out: Path, shards: Path, ids: list) -> None:
    """Refuse at once (not after writing most of it) an observations.h5 that the disk cannot hold:
    its size estimated from a few configs written, compressed, in memory."""
    import io

    import h5py

    shapes = {k: a.shape for k, a in read_shard(shards / f"{ids[0]}.npz").items()}
    sample = sorted({ids[0], ids[len(ids) // 2], ids[-1]}, key=ids.index)
    buf, strings = io.BytesIO(), 0
    with _sigint_deferred(), h5py.File(buf, "w") as h5:  # (a Ctrl-C inside a BytesIO write would fail it)
        sets = _create_observations(h5, shapes, len(sample))
        for k, i in enumerate(sample):
            row = _observation_row(shards, i, shapes)
            strings += len(row["views"]) + len(i)
            for key, value in row.items():
                sets[key][k] = value
        h5.flush()
        chunks = sum(sets[key].id.get_storage_size() for key in OBS_DTYPES)
        overhead = len(buf.getbuffer()) - chunks  # metadata, mostly
    per_config = (chunks + strings) / len(sample) + 32 * len(CHECKED) + 64
    need = per_config * len(ids) + overhead
    free = shutil.disk_usage(out).free
    if free < need:
        raise VglbError(f"could not write {out / OBSERVATIONS}: it needs about {need / 1e6:.3g} MB and "
                        f"{out} has {free / 1e6:.3g} MB free; what was collected so far is kept: run the same "
                        "command again once there is space to resume")


def load_labels(out: Path, verify: bool = False, observations: bool = True) -> tuple[dict, list[dict]]:
    """The manifest and the label rows (from labels.parquet, or the journal while collecting).
    `verify`: also read every observation and check it against its checksum (verify_observations);
    `observations=False`: the labels alone, the observations not looked at."""
    out = Path(out)
    m = read_manifest(out)
    if m.get("finalised"):
        import pyarrow.parquet as pq

        try:
            rows = pq.read_table(out / LABELS).to_pylist()
        except Exception as err:
            raise _damaged(out, LABELS, f"is missing or unreadable ({type(err).__name__})") from err
        names = [b["name"] for b in m["behaviors"]]
        want = {(i, n) for i in m["config_ids"] for n in names}
        columns = set(COLUMNS) if m["schema_version"] >= 2 else set(COLUMNS) - {"physics", "artefacts"}
        keys = [(r["config_id"], r["behavior"]) for r in rows] if all(set(r) == columns for r in rows) else []
        if len(keys) != len(want) or set(keys) != want:
            raise _damaged(out, LABELS, f"does not hold one row per config and behavior ({len(want)})")
        if observations and not is_table(out):
            _check_observations(out, m)
            if verify:
                verify_observations(out, m)
    else:
        rows = _journal_rows(out, m["repeats"])
    return m, rows


class DamagedDataset(VglbError):
    """A finalised dataset whose labels.parquet or observations.h5 is missing or unreadable;
    `damage` says which, without the advice."""

    def __init__(self, damage: str, how: str):
        super().__init__(f"{damage}; {how}")
        self.damage = damage


def _damaged(out: Path, name: str, what: str) -> DamagedDataset:
    if (out / JOURNAL).is_file():
        how = f"run the same 'vglb collect' again to rebuild it from its {JOURNAL} (no rollout is run again)"
    elif name == OBSERVATIONS:  # the labels are whole: render the observations again
        how = f"'vglb dataset observe {out}' renders them again (no rollout is run)"
    else:
        how = f"delete {out} and run 'vglb collect' again to rebuild it"
    return DamagedDataset(f"{out} is damaged: its {name} {what}", how)


def intact(out: Path) -> bool:
    """Whether a finalised dataset's files are all there and readable, every observation
    matching its checksum (verify_observations); a label table is not (it has no observations)."""
    try:
        load_labels(out, verify=True)
    except DamagedDataset:
        return False
    return not is_table(out)


def reopen(out: Path) -> None:
    """Make a finalised dataset whose files are damaged a collection again, if its journal holds
    every label: collecting then observes the configs again and writes the files anew. Call it
    holding the collection lock."""
    m = read_manifest(out)
    if not m.get("finalised"):
        return
    try:
        load_labels(out, verify=True)
        if is_table(out):  # collecting would find nothing to run: rendering is observe's
            raise table_without_observations(out)
        return
    except DamagedDataset as err:
        damage = err
    n = len(m["config_ids"]) * len(m["behaviors"])
    try:
        complete = len(_journal_rows(out, m["repeats"])) == n
    except VglbError:
        complete = False
    if not complete:
        try:
            load_labels(out, observations=False)
            how = f"'vglb dataset observe {out}' renders its observations again (no rollout is run)"
        except VglbError:
            how = f"delete {out} and run 'vglb collect' again"
        raise VglbError(f"{damage.damage}, and its {JOURNAL} cannot rebuild it (missing, damaged or "
                        f"incomplete); {how}")
    m["finalised"] = False
    _atomic_text(out / MANIFEST, json.dumps(m, indent=1))
    print(f"vglb: {damage.damage}; building it again from its {JOURNAL}", file=sys.stderr)


def _check_observations(out: Path, m: dict) -> None:
    """That observations.h5 opens and holds every config (lengths and ids only: no arrays read)."""
    import h5py

    try:
        with h5py.File(out / OBSERVATIONS, "r") as h5:
            n = len(m["config_ids"])
            short = [k for k in SHARD_KEYS + ("config_id",) if k not in h5 or h5[k].shape[:1] != (n,)]
            ids = [] if short else [i.decode() if isinstance(i, bytes) else i for i in h5["config_id"][:]]
    except Exception as err:  # OSError for a missing, truncated or foreign file
        raise _damaged(out, OBSERVATIONS, f"is missing or unreadable ({type(err).__name__})") from err
    if short or ids != m["config_ids"]:
        raise _damaged(out, OBSERVATIONS,
                       f"does not hold every config (bad or missing: {', '.join(short) or 'config_id'})")


def _first_line(err: BaseException) -> str:
    text = str(err).strip()
    return f"{type(err).__name__}: {text.splitlines()[0][:200]}" if text else type(err).__name__


def _has_checksums(h5, n: int) -> bool:
    """Whether observations.h5 (open) has its checksums (False: a file written before them)."""
    if CHECKSUMS not in h5:
        return False
    d = h5[CHECKSUMS]
    try:
        of = json.loads(d.attrs.get("of", "null"))
    except (TypeError, ValueError):
        of = None
    if d.shape != (n, len(CHECKED), 32) or of != list(CHECKED):
        raise ValueError(f"its {CHECKSUMS} dataset is malformed (shape {d.shape}, of {of})")
    return True


_VERIFY_BLOCK = 16  # configs read at once


def verify_observations(out: Path, m: dict) -> dict:
    """Read every config's observation in observations.h5 and check it against its checksum
    (a file written before checksums: only that every chunk reads); a DamagedDataset naming the
    first damaged config otherwise. Returns {"checksums": "sha256" or "none"}."""
    import h5py

    out, ids = Path(out), m["config_ids"]
    n = len(ids)
    try:
        h5 = h5py.File(out / OBSERVATIONS, "r")
    except Exception as err:
        raise _damaged(out, OBSERVATIONS, f"is missing or unreadable ({type(err).__name__})") from err
    with h5:
        try:
            has = _has_checksums(h5, n)
            sums = h5[CHECKSUMS][:] if has else None
        except Exception as err:
            raise _damaged(out, OBSERVATIONS, f"has unreadable checksums ({_first_line(err)})") from err
        for s in range(0, n, _VERIFY_BLOCK):
            e = min(n, s + _VERIFY_BLOCK)
            try:
                block = {key: h5[key][s:e] for key in CHECKED}
            except Exception:  # find the first config that does not read
                for k in range(s, e):
                    for key in CHECKED:
                        try:
                            h5[key][k]
                        except Exception as err:
                            raise _damaged(out, OBSERVATIONS, f"cannot be read at config {ids[k]} (row {k} of {n}, "
                                           f"{key}: {_first_line(err)})") from err
                raise
            if sums is None:
                continue
            for k in range(s, e):
                for j, key in enumerate(CHECKED):
                    if _digest(block[key][k - s]) != sums[k, j].tobytes():
                        raise _damaged(out, OBSERVATIONS, f"fails its checksum at config {ids[k]} "
                                                          f"(row {k} of {n}, {key})")
    return {"checksums": "sha256" if has else "none"}


def observation_checksums(out: Path) -> str:
    """"sha256" if a finalised dataset's observations.h5 has its checksums, "none" if it was
    written before them (cheap: nothing verified)."""
    import h5py

    m = read_manifest(out)
    try:
        with h5py.File(Path(out) / OBSERVATIONS, "r") as h5:
            return "sha256" if _has_checksums(h5, len(m["config_ids"])) else "none"
    except Exception as err:
        raise _damaged(Path(out), OBSERVATIONS, f"has unreadable checksums ({_first_line(err)})") from err


def info(out: Path, verify: bool = True) -> dict:
    """Schema, counts and the per-behavior (and per-category) success table of a dataset.
    Holds the labels' summary only, so equal labels print equal JSON. `verify`: read every
    observation and check its checksum (verify_observations; a DamagedDataset if one fails)."""
    m, rows = load_labels(out)
    observations = None
    if m.get("finalised") and is_table(out):
        observations = {"rendered": False}
    elif m.get("finalised"):
        observations = {"rendered": True,
                        **(verify_observations(out, m) if verify else {"checksums": observation_checksums(out)})}
    names = [b["name"] for b in m["behaviors"]]
    configs = read_configs(out, m)
    category = {c["id"]: c["category"] for c in configs}
    rate = {(r["config_id"], r["behavior"]): r["success_rate"] for r in rows}
    done_ids = [i for i in m["config_ids"] if all((i, n) in rate for n in names)]
    summary = {"format": FORMAT, "schema_version": m["schema_version"], "world": m.get("world"),
               "task": m["task"], "split": m["split"],
               "finalised": bool(m.get("finalised")), "repeats": m["repeats"], "state_source": m["state_source"],
               "counts": {"configs": len(m["config_ids"]), "configs_done": len(done_ids), "behaviors": len(names),
                          "pairs_done": len(rows), "rollouts": int(sum(r["rollouts"] for r in rows)),
                          "inferred_pairs": sum(any(x.startswith("inferred:") for x in r["reasons"][:1])
                                                for r in rows)}}
    if observations is not None:
        summary["observations"] = observations
    if not done_ids or not names:  # (no behaviors: a dataset of observations only, from the Python API)
        return summary
    mat = np.array([[rate[(i, n)] for n in names] for i in done_ids])
    cats = sorted({category[i] for i in done_ids})
    per_cat = {c: np.array([category[i] == c for i in done_ids]) for c in cats}
    best_fixed = int(np.argmax(mat.mean(0)))
    summary["behaviors"] = {n: {"success_rate": round(float(mat[:, j].mean()), 4),
                                "labelled_success": round(float((mat[:, j] >= SUCCESS_THRESHOLD).mean()), 4),
                                "per_category": {c: round(float(mat[sel, j].mean()), 4) for c, sel in per_cat.items()},
                                # configs where no behavior does better (ties count), some succeeding
                                "best_for": int(((mat[:, j] >= mat.max(1)) & (mat.max(1) > 0)).sum())}
                            for j, n in enumerate(names)}
    summary["oracle"] = {"success_rate": round(float(mat.max(1).mean()), 4),
                         "labelled_success": round(float((mat.max(1) >= SUCCESS_THRESHOLD).mean()), 4),
                         "per_category": {c: round(float(mat[sel].max(1).mean()), 4) for c, sel in per_cat.items()}}
    summary["best_fixed"] = {"behavior": names[best_fixed], "success_rate": round(float(mat[:, best_fixed].mean()), 4),
                             "per_category": {c: round(float(mat[sel, best_fixed].mean()), 4) for c, sel in per_cat.items()}}
    summary["categories"] = {c: int(sel.sum()) for c, sel in per_cat.items()}
    if m["schema_version"] >= 2:  # the hand's physics: successes a real Franka Hand could not have had
        art = {(r["config_id"], r["behavior"]): r["artefacts"] for r in rows}
        clean = np.array([[(rate[(i, n)] * m["repeats"] - art[(i, n)]) / m["repeats"] for n in names]
                          for i in done_ids])
        done = [r for r in rows if r["config_id"] in set(done_ids)]
        won = [p for r in done for reason, p in zip(r["reasons"], json.loads(r["physics"])) if reason == "success"]
        summary["successes"] = len(won)
        summary["artefact_successes"] = int(sum(r["artefacts"] for r in done))
        summary["successes_physics"] = {  # what the hand did in the successes (m, N): medians and worst
            k: {"median": round(float(np.median(v)), 4), "max": round(float(np.max(v)), 4)}
            for k in ("max_finger_gap", "max_penetration", "max_external_force", "grip_force_lifted")
            if (v := [p[k] for p in won if p[k] is not None])}
        summary["successes_deeper_than_1_5mm"] = sum(p["max_penetration"] > 0.0015 for p in won)
        summary["oracle_clean"] = {
            "success_rate": round(float(clean.max(1).mean()), 4),
            "per_category": {c: round(float(clean[sel].max(1).mean()), 4) for c, sel in per_cat.items()},
            "unsolved_configs": int((clean.max(1) == 0).sum())}
        # Why the configs that no clean success solves fail: their rollouts' reasons, per category.
        unsolved = {i for i, row in zip(done_ids, clean) if row.max() == 0}
        why: dict = {}
        for r in done:
            if r["config_id"] in unsolved:
                why.setdefault(category[r["config_id"]], Counter()).update(x for x in r["reasons"] if x != "success")
        summary["unsolved"] = {c: {"configs": int(sum(1 for i in unsolved if category[i] == c)),
                                   "reasons": dict(why[c].most_common())} for c in sorted(why)}
    return summary


def failure_fractions(rows: list[dict], config_ids: list[str], behaviors: list[str], repeats: int) -> dict:
    """{reason: [configs, behaviors] array}: the fraction of each pair's repeats that failed
    with that reason. Rollouts the early stop did not run are failures (as in the success
    rate) shared out in the proportions of the pair's observed failures."""
    row = {c: i for i, c in enumerate(config_ids)}
    col = {b: j for j, b in enumerate(behaviors)}
    out: dict = {}
    for r in rows:
        if r["config_id"] not in row or r["behavior"] not in col:
            continue
        failed = [x for x in r["reasons"] if x != "success"]
        if not failed:
            continue
        share = (repeats - r["successes"]) / repeats / len(failed)
        for x in failed:
            arr = out.setdefault(x, np.zeros((len(config_ids), len(behaviors)), np.float32))
            arr[row[r["config_id"]], col[r["behavior"]]] += share
    return out


class LabelDataset:
    """A map-style dataset (works with torch.utils.data.DataLoader) over a finalised directory.

    Item i: the observation of config i (rgb, depth, mask as int64, K, extrinsics, box, pose,
    goal), its success rates over the behaviors (in manifest order) and the binary labels.
    `observations=False`: the labels alone (a label table's will do; items cannot be read)."""

    def __init__(self, path, threshold: float = SUCCESS_THRESHOLD, observations: bool = True):
        self.path = Path(path)
        m, rows = load_labels(self.path)
        if not m.get("finalised"):
            raise VglbError(f"{self.path} is still being collected: run the same 'vglb collect' again to finish it")
        if observations and is_table(self.path):
            raise table_without_observations(self.path)
        if m.get("world") != WORLD_VERSION:  # labels are outcomes in one world: another's would mislead
            raise VglbError(f"{self.path} holds labels of world {m.get('world')}; this vglb simulates world "
                            f"{WORLD_VERSION}: collect them again ('vglb collect' into a new --out)")
        self.manifest = m
        self.behaviors = [b["name"] for b in m["behaviors"]]
        self.config_ids = m["config_ids"]
        col = {n: j for j, n in enumerate(self.behaviors)}
        row = {i: k for k, i in enumerate(self.config_ids)}
        self.success_rate = np.zeros((len(self.config_ids), len(self.behaviors)), np.float32)
        for r in rows:
            self.success_rate[row[r["config_id"]], col[r["behavior"]]] = r["success_rate"]
        self.labels = (self.success_rate >= threshold).astype(np.float32)
        self.failure_fractions = failure_fractions(rows, self.config_ids, self.behaviors, m["repeats"])
        self.configs = read_configs(self.path, m)
        self._h5 = None

    def __len__(self) -> int:
        return len(self.config_ids)

    def _file(self):
        if self._h5 is None:  # opened lazily: one handle per DataLoader worker
            import h5py

            self._h5 = h5py.File(self.path / OBSERVATIONS, "r")
        return self._h5

    def __getitem__(self, i: int) -> dict:
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        try:
            h5 = self._file()
            item = {k: h5[k][i] for k in ("rgb", "depth", "K", "extrinsics", "box", "pose", "goal", "mask")}
        except Exception as err:  # h5py: OSError, RuntimeError, KeyError... naming no file
            raise _damaged(self.path, OBSERVATIONS, f"cannot be read at config {self.config_ids[i]} "
                                                    f"(row {i}: {_first_line(err)})") from err
        item["mask"] = item["mask"].astype(np.int64)
        item["success_rate"] = self.success_rate[i]
        item["label"] = self.labels[i]
        item["index"] = i
        return item


class CombinedLabels:
    """Several finalised label datasets of one task and one behavior list, read as one dataset
    (e.g. train-xl and train-everyday trained on together): their configs in the order given,
    item i as LabelDataset's with `index` counted over all of them."""

    def __init__(self, paths, threshold: float = SUCCESS_THRESHOLD):
        self.parts = [LabelDataset(p, threshold) for p in paths]
        if not self.parts:
            raise VglbError("no label datasets given")
        first = self.parts[0]
        for other in self.parts[1:]:
            if other.manifest["task"] != first.manifest["task"]:
                raise VglbError(f"{other.path} labels {other.manifest['task']}, {first.path} {first.manifest['task']}: "
                                "one task per training")
            if other.behaviors != first.behaviors:
                raise VglbError(f"{other.path} and {first.path} label different behaviors: collect both with the same "
                                "--behaviors")
        self.path, self.manifest, self.behaviors = first.path, first.manifest, first.behaviors
        self.config_ids = [i for p in self.parts for i in p.config_ids]
        if len(set(self.config_ids)) < len(self.config_ids):
            raise VglbError("the label datasets share configs: each config may be trained on once")
        self.configs = [c for p in self.parts for c in p.configs]
        self.success_rate = np.concatenate([p.success_rate for p in self.parts])
        self.labels = np.concatenate([p.labels for p in self.parts])
        reasons = sorted({x for p in self.parts for x in p.failure_fractions})
        self.failure_fractions = {x: np.concatenate([p.failure_fractions.get(x, np.zeros_like(p.success_rate))
                                                     for p in self.parts]) for x in reasons}
        self._starts = np.cumsum([0] + [len(p) for p in self.parts])

    def __len__(self) -> int:
        return int(self._starts[-1])

    def __getitem__(self, i: int) -> dict:
        if not -len(self) <= i < len(self):
            raise IndexError(i)
        i %= len(self)
        k = int(np.searchsorted(self._starts, i, side="right")) - 1
        item = self.parts[k][i - int(self._starts[k])]
        item["index"] = i
        return item


def open_labels(paths):
    """One label dataset directory as LabelDataset, several (a list) as CombinedLabels."""
    if isinstance(paths, (str, Path)):
        return LabelDataset(paths)
    paths = list(paths)
    return LabelDataset(paths[0]) if len(paths) == 1 else CombinedLabels(paths)
