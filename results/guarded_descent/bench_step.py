"""The control step's cost with the guard unarmed, armed, and in a tree without it: the hand
moving in free space and pressing on the table's edge region, 400 control steps of
step_with_reflex per run, best of 7 runs (s per control step). Run from each tree:

    PYTHONPATH=<tree> .venv/bin/python results/guarded_descent/bench_step.py
"""
import inspect
import time

import numpy as np

from vglb.sim import physics as P
from vglb.sim.scene import SUBSTEPS
from vglb.world import TABLE_TOP

STEPS = 400


def run(guarded: bool) -> float:
    model, data, ctrl, tcp = P._scene(None)
    reflex = P.CollisionReflex(model)
    has_guard = "guard" in inspect.signature(P.step_with_reflex).parameters
    best = float("inf")
    for _ in range(7):
        ctrl.reset()
        reflex.reset()
        t0 = time.perf_counter()
        for k in range(STEPS):
            # up and down above the table, the fingers closing and opening: no contact to stop on
            z = TABLE_TOP + 0.10 + 0.05 * np.sin(k / 20)
            ctrl.command(np.array([0.5, 0.05 * np.cos(k / 30), z]), P.top_down_rotation(0.0), float(k // 50 % 2))
            if has_guard:
                # armed along +z: the hand moves both ways but touches nothing, so it never fires
                g = P.Guard((0.0, 0.0, 1.0)) if guarded else None
                P.step_with_reflex(model, data, ctrl, reflex, SUBSTEPS, guard=g)
            else:
                P.step_with_reflex(model, data, ctrl, reflex, SUBSTEPS)
        best = min(best, (time.perf_counter() - t0) / STEPS)
    return best


if __name__ == "__main__":
    print(f"unarmed: {run(False) * 1e3:.3f} ms per control step")
    if "guard" in inspect.signature(P.step_with_reflex).parameters:
        print(f"armed:   {run(True) * 1e3:.3f} ms per control step")
