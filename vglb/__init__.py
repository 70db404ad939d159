"""vglb: a visually-grounded library of behaviors for table-top manipulation."""
import ctypes.util
import os


def _choose_gl_backend() -> None:
    # Headless rendering: EGL (Mesa renders on the CPU), OSMesa where no EGL library exists.
    # MuJoCo reads MUJOCO_GL when it is first imported, so this runs before any import of it.
    if "MUJOCO_GL" in os.environ:
        return
    if ctypes.util.find_library("EGL") is None and ctypes.util.find_library("OSMesa") is not None:
        os.environ["MUJOCO_GL"] = "osmesa"
    else:
        os.environ["MUJOCO_GL"] = "egl"
    os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])


_choose_gl_backend()

__version__ = "0.1.0"

from vglb import tasks as _tasks  # noqa: E402,F401  (registers vglb/Grasp-v0, vglb/Push-v0)
