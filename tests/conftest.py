import os

import pytest

# Tests must not write into the user's cache: a fresh one per session keeps them honest too
# (asset building and mesh decomposition run at least once).
os.environ.setdefault("VGLB_CACHE", os.path.join(os.path.dirname(__file__), "..", ".pytest_cache", "vglb"))

import vglb  # noqa: E402,F401  (chooses the GL backend before mujoco is imported)


@pytest.fixture
def grasp_env():
    from vglb.tasks.tabletop import GraspEnv

    env = GraspEnv(split="test", render_views=False)
    yield env
    env.close()
