"""requirements.lock holds exactly what pyproject.toml needs, each at one version, hash-pinned.

What it should hold is the closure of pyproject.toml's dependencies, `test` extra and build-system
requires, followed through the installed distributions' metadata (tools/lock.py computes the same
when it writes the lock). A dependency added to pyproject.toml but not locked fails here, and so
does a lock entry that nothing needs any more, or one this environment doesn't have at that version.
"""

import importlib.util
import re
from pathlib import Path

import pytest
from packaging.utils import canonicalize_name
from packaging.version import InvalidVersion, Version

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = ROOT / "pyproject.toml"
LOCK = ROOT / "requirements.lock"

_spec = importlib.util.spec_from_file_location("_lock_tool", ROOT / "tools" / "lock.py")
lock_tool = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(lock_tool)

ENTRY = re.compile(r"([A-Za-z0-9](?:[A-Za-z0-9._-]*[A-Za-z0-9])?)==(\S+)((?:\s+--hash=sha256:[0-9a-f]{64})+)")


def lock_entries(text: str) -> tuple[dict[str, Version], list[str]]:
    """name -> pinned version, and what is wrong with the file's form."""
    pins: dict[str, Version] = {}
    problems = []
    logical = re.sub(r"\\\n", " ", text)  # pip's line continuations
    for line in logical.splitlines():
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        m = ENTRY.fullmatch(line)
        if not m:
            problems.append(f"not `name==version --hash=sha256:...`: {line[:80]}")
            continue
        name = canonicalize_name(m.group(1))
        try:
            version = Version(m.group(2))
        except InvalidVersion:
            problems.append(f"{name}: invalid version {m.group(2)!r}")
            continue
        if name in pins:
            problems.append(f"{name}: locked twice")
        pins[name] = version
    return pins, problems


def check_lock(pyproject: Path, lock: Path) -> list[str]:
    """Everything wrong with the lock, given pyproject.toml and this environment ([] when none)."""
    pins, problems = lock_entries(lock.read_text())
    roots = [r for r in lock_tool.roots(pyproject) if r.marker is None or r.marker.evaluate()]
    for req in roots:
        name = canonicalize_name(req.name)
        if name not in pins:
            problems.append(f"{req}: required by pyproject.toml, not in the lock")
        elif not req.specifier.contains(pins[name], prereleases=True):
            problems.append(f"{name}=={pins[name]} in the lock does not satisfy pyproject.toml's {req}")
    found, missing = lock_tool.closure(roots)
    for name in missing:
        problems.append(f"{name}: needed, not installed here (pip install it, then tools/lock.py)")
    for name in sorted(set(found) - set(pins)):
        problems.append(f"{name}: needed, not in the lock")
    for name in sorted(set(pins) - set(found) - set(missing)):
        problems.append(f"{name}: in the lock, nothing in pyproject.toml needs it")
    for name in sorted(set(found) & set(pins)):
        have = Version(found[name].version)
        if Version(have.public) != pins[name]:
            problems.append(f"{name}: locked {pins[name]}, installed {have}")
    return problems


def test_lock_matches_pyproject_and_environment():
    assert check_lock(PYPROJECT, LOCK) == []


def _drop(text: str, name: str) -> str:
    out = re.sub(rf"^{name}==.*?(?<!\\)\n", "", text, count=1, flags=re.M | re.S)
    assert out != text
    return out


def _add_dependency(text: str, req: str) -> str:
    out = text.replace("dependencies = [\n", f'dependencies = [\n    "{req}",\n', 1)
    assert out != text
    return out


PINS, _ = lock_entries(LOCK.read_text())
FAKE_HASH = "--hash=sha256:" + "0" * 64

# name: (edit of pyproject.toml, edit of the lock, a problem check_lock must report)
CRAFTED = {
    "dependency added, not locked": (
        lambda p: _add_dependency(p, "pip>=20"), None, "pip>=20: required by pyproject.toml, not in the lock"),
    "dependency added, not even installed": (
        lambda p: _add_dependency(p, "vglb-no-such-package>=1"), None, "vglb-no-such-package: needed, not installed"),
    "specifier the pin misses": (
        lambda p: p.replace('"pytest>=8"', '"pytest>=999"'), None,
        f"pytest=={PINS.get('pytest')} in the lock does not satisfy pyproject.toml's pytest>=999"),
    "stale entry": (
        None, lambda t: t + f"vglb-stale==1.0 \\\n    {FAKE_HASH}\n", "vglb-stale: in the lock, nothing"),
    "transitive entry missing": (None, lambda t: _drop(t, "pluggy"), "pluggy: needed, not in the lock"),
    "version the environment lacks": (
        None, lambda t: t.replace(f"\ntqdm=={PINS.get('tqdm')} ", "\ntqdm==0.0.1 "), "tqdm: locked 0.0.1, installed"),
    "entry without a hash": (None, lambda t: t + "vglb-stale==1.0\n", "--hash=sha256:...`: vglb-stale==1.0"),
    "entry not pinned": (None, lambda t: t + f"vglb-stale>=1.0 {FAKE_HASH}\n", "--hash=sha256:...`: vglb-stale>=1.0"),
}


@pytest.mark.parametrize("case", list(CRAFTED))
def test_crafted_mismatch_is_caught(case, tmp_path):
    edit_pyproject, edit_lock, expected = CRAFTED[case]
    pyproject, lock = tmp_path / "pyproject.toml", tmp_path / "requirements.lock"
    pyproject.write_text((edit_pyproject or str)(PYPROJECT.read_text()))
    lock.write_text((edit_lock or str)(LOCK.read_text()))
    problems = check_lock(pyproject, lock)
    assert any(expected in p for p in problems), problems
