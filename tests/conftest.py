import os

import pytest

# Tests must not write into the user's cache: a fresh one per session keeps them honest too
# (asset building and mesh decomposition run at least once).
os.environ.setdefault("VGLB_CACHE", os.path.join(os.path.dirname(__file__), "..", ".pytest_cache", "vglb"))
# One thread per process for torch and BLAS (read when torch loads; inherited by the CLI
# subprocesses the tests start): the suite runs in two pytest-xdist workers (pyproject's addopts),
# and two processes of two threads each on two cores take far longer than one each. It is also
# what the serial suite ran with: train_rl and the cloning trainers set one thread in-process.
os.environ.setdefault("OMP_NUM_THREADS", "1")

import vglb  # noqa: E402,F401  (chooses the GL backend before mujoco is imported)

SHARED_SCOPES = ("class", "module", "package", "session")


def pytest_collection_modifyitems(config, items):
    """Tests that share one of this suite's fixtures wider than a test (a module's label set,
    trained model or env) run in one pytest-xdist worker, so it is built once: each gets the
    xdist_group of the file that defines the fixture (--dist loadgroup, pyproject's addopts).
    Every other test goes to whichever worker is free."""
    if not config.pluginmanager.hasplugin("xdist"):
        return
    for item in items:
        info = getattr(item, "_fixtureinfo", None)
        if info is None:
            continue
        groups = {defs[-1].baseid for defs in info.name2fixturedefs.values()
                  if defs and defs[-1].scope in SHARED_SCOPES and defs[-1].baseid}  # baseid "": pytest's own
        for group in sorted(groups):
            item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture
def grasp_env():
    from vglb.tasks.tabletop import GraspEnv

    env = GraspEnv(split="test", render_views=False)
    yield env
    env.close()
