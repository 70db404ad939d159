"""Write requirements.lock: the exact versions installed in .venv, with every published sha256.

    .venv/bin/python tools/lock.py            # rewrite requirements.lock
    .venv/bin/python tools/lock.py --dry-run  # print it instead
    .venv/bin/python tools/lock.py --installed  # one line: is .venv exactly the lock? (make setup)

What is locked is the closure of pyproject.toml's `dependencies`, its `test` extra and its
`[build-system] requires` (setuptools: `make setup` builds the editable install without build
isolation), followed through the installed distributions' metadata (markers evaluated for this
interpreter, extras followed). Versions are those installed; the hashes are all of PyPI's files for
that version, plus any file of it in pip's find-links folders (this disk's CPU build of torch).
A version installed with a local label (torch 2.13.0+cpu) is pinned by its public version
(torch==2.13.0), which both PyPI's files and the local one satisfy. With PyPI in view pip prefers
PyPI's (hashed) links, so `make setup` installs torch first with --no-index: the local file only.

After changing a dependency: install it into .venv (pip install ...), run this, commit both files.
tests/test_install_lock.py fails until the lock matches pyproject.toml again.
"""

from __future__ import annotations

import argparse
import functools
import hashlib
import importlib.metadata as md
import json
import os
import shlex
import subprocess
import sys
import tomllib
import urllib.error
import urllib.parse
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name, parse_sdist_filename, parse_wheel_filename
from packaging.version import InvalidVersion, Version

ROOT = Path(__file__).resolve().parent.parent
LOCK = ROOT / "requirements.lock"
# The project-level JSON API (the per-version one, /pypi/NAME/VERSION/json, isn't served here).
PYPI = "https://pypi.org/pypi/{name}/json"

HEADER = """\
# Exact versions for `make setup`: pip install --require-hashes --no-deps -r requirements.lock.
# The closure of pyproject.toml's dependencies, `test` extra and build-system requires, each with
# every sha256 PyPI publishes for its version{local}.
# Generated, not edited: after changing a dependency, install it into .venv and run
# `.venv/bin/python tools/lock.py`; tests/test_install_lock.py checks this file against
# pyproject.toml and the installed metadata.
"""


def roots(pyproject: Path) -> list[Requirement]:
    """The requirements pyproject.toml names: dependencies, the test extra, build-system requires."""
    data = tomllib.loads(pyproject.read_text())
    project = data["project"]
    names = (
        list(project.get("dependencies", []))
        + list(project.get("optional-dependencies", {}).get("test", []))
        + list(data.get("build-system", {}).get("requires", []))
    )
    return [Requirement(r) for r in names]


def closure(reqs: list[Requirement]) -> tuple[dict[str, md.Distribution], list[str]]:
    """Every installed distribution the requirements need, by canonical name, and what's missing.

    Follows each distribution's `Requires-Dist`, keeping a requirement when its marker holds for
    this interpreter with no extra or with one of the extras asked of that distribution."""
    found: dict[str, md.Distribution] = {}
    extras_done: dict[str, set[str]] = {}
    missing: list[str] = []
    todo = [r for r in reqs if r.marker is None or r.marker.evaluate()]
    while todo:
        req = todo.pop()
        name = canonicalize_name(req.name)
        wanted = {canonicalize_name(e) for e in req.extras}
        done = extras_done.get(name)
        if done is not None and wanted <= done:
            continue
        if (hit := _installed(name)) is None:
            if name not in missing:
                missing.append(name)
            continue
        found[name], requires = hit
        new = wanted - (done or set())
        contexts = [""] + sorted(new) if done is None else sorted(new)
        extras_done[name] = (done or set()) | wanted
        for sub in requires:
            if sub.marker is None or any(sub.marker.evaluate({"extra": e}) for e in contexts):
                todo.append(sub)
    return found, missing


@functools.cache
def _installed(name: str) -> tuple[md.Distribution, tuple[Requirement, ...]] | None:
    """The installed distribution and its parsed Requires-Dist (once a process: the environment
    is taken not to change under it)."""
    try:
        dist = md.distribution(name)
    except md.PackageNotFoundError:
        return None
    return dist, tuple(Requirement(r) for r in dist.requires or [])


def find_links() -> list[Path]:
    """pip's find-links folders, as `pip config list` and PIP_FIND_LINKS give them."""
    out = subprocess.run(
        [sys.executable, "-m", "pip", "config", "list"], capture_output=True, text=True
    ).stdout
    values = [os.environ.get("PIP_FIND_LINKS", "")]
    for line in out.splitlines():
        key, _, value = line.partition("=")
        if key.endswith(".find-links"):
            values.append(value.strip().strip("'\""))
    dirs = []
    for value in values:
        for item in shlex.split(value):
            path = Path(urllib.parse.urlparse(item).path if item.startswith("file:") else item)
            if path.is_dir() and path not in dirs:
                dirs.append(path)
    return dirs


def local_files(name: str, version: Version, dirs: list[Path]) -> list[Path]:
    """Files in find-links folders of this distribution at this public version (any local label)."""
    hits = []
    for d in dirs:
        for f in sorted(d.iterdir()):
            try:
                if f.name.endswith(".whl"):
                    fname, fversion, _, _ = parse_wheel_filename(f.name)
                else:
                    fname, fversion = parse_sdist_filename(f.name)
            except ValueError:
                continue
            if canonicalize_name(fname) == name and Version(fversion.public) == version:
                hits.append(f)
    return hits


def pypi_hashes(name: str, version: Version) -> list[str]:
    """sha256 of every file PyPI publishes for this version (none where it has no such release)."""
    try:
        with urllib.request.urlopen(PYPI.format(name=name), timeout=60) as resp:
            releases = json.load(resp)["releases"]
    except urllib.error.HTTPError as e:
        if e.code == 404:
            return []
        raise
    files = [f for v, fs in releases.items() if _same(v, version) for f in fs]
    return [f["digests"]["sha256"] for f in files]


def _same(text: str, version: Version) -> bool:
    try:
        return Version(text) == version
    except InvalidVersion:  # old releases with pre-PEP 440 version strings
        return False


def sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def render(pyproject: Path) -> tuple[str, int]:
    found, missing = closure(roots(pyproject))
    if missing:
        sys.exit(f"not installed in this environment: {', '.join(missing)} (pip install them first)")
    dirs = find_links()
    pins = {name: Version(Version(dist.version).public) for name, dist in found.items()}
    with ThreadPoolExecutor(8) as pool:
        published = dict(zip(pins, pool.map(lambda n: pypi_hashes(n, pins[n]), pins)))
    blocks, local = [], []
    for name in sorted(pins):
        hashes = list(published[name])
        for f in local_files(name, pins[name], dirs):
            if (digest := sha256(f)) not in hashes:
                hashes.append(digest)
                local.append(f.name)
        if not hashes:
            sys.exit(f"{name}=={pins[name]}: no published file and none in find-links")
        lines = [f"{name}=={pins[name]}"] + [f"    --hash=sha256:{h}" for h in sorted(hashes)]
        blocks.append(" \\\n".join(lines))
    where = "".join(f",\n# and of {f}, in pip's find-links" for f in local)
    return HEADER.format(local=where) + "\n".join(blocks) + "\n", len(blocks)


def pins_in(lock: Path) -> dict[str, str]:
    """name -> version of each `name==version` entry in a lock file."""
    pins = {}
    for line in lock.read_text().splitlines():
        head = line.split("#", 1)[0].strip()
        if "==" in head and not head.startswith("--"):
            name, _, version = head.split()[0].partition("==")
            pins[canonicalize_name(name)] = version
    return pins


def installed(lock: Path) -> int:
    """One line: does this environment hold exactly the lock's versions? (exit 1 where not)"""
    pins = pins_in(lock)
    have = {canonicalize_name(d.metadata["Name"]): d.version for d in md.distributions()}
    wrong = [
        f"{n}=={v} (installed: {have.get(n, 'none')})"
        for n, v in sorted(pins.items())
        if n not in have or Version(Version(have[n]).public) != Version(v)
    ]
    extra = sorted(set(have) - set(pins) - {"pip", "vglb"})
    local = [f"{n} {have[n]}" for n in sorted(pins) if n in have and Version(have[n]).local]
    if wrong:
        print(f"{lock.name}: {len(wrong)} of {len(pins)} not as locked: {', '.join(wrong)}")
        return 1
    line = f"{lock.name}: all {len(pins)} packages installed as locked"
    line += f" ({', '.join(local)})" if local else ""
    line += f"; also installed, not locked: {', '.join(extra)}" if extra else ""
    print(line)
    return 0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pyproject", type=Path, default=ROOT / "pyproject.toml")
    ap.add_argument("--lock", type=Path, default=LOCK, help="the lock file to write or check")
    ap.add_argument("--dry-run", action="store_true", help="print the lock instead of writing it")
    ap.add_argument(
        "--installed", action="store_true", help="only check this environment against the lock"
    )
    args = ap.parse_args()
    if args.installed:
        sys.exit(installed(args.lock))
    text, count = render(args.pyproject)
    if args.dry_run:
        sys.stdout.write(text)
    else:
        args.lock.write_text(text)
        print(f"{args.lock.name}: {count} packages")


if __name__ == "__main__":
    main()
