"""Seeded grasp rollouts for the guarded descent's before/after (issue 42).

30 grasp test configs (numpy default_rng(7), as out/grasp_same.py picks them) x every grasp
behavior, one rollout each with rollout_seed(config.id, name, 0), control="pose", ground truth
state, full length. Run it from a tree (PYTHONPATH=<tree>) and compare two outputs with
table.py. Per rollout: reason, steps, the guard's stop force (None: no stop, or a tree without
the guard), the behavior's last phase, the peak of the reflex's own estimate (the robot's net
contact force averaged over its 40 ms window, largest axis, every physics step: a shadow of
the window computed beside the real one), and for a success how many of the last steps the
object spent within the 5 cm of the goal, and the step the carry began.

    PYTHONPATH=/tmp/guard_base .venv/bin/python results/guarded_descent/measure.py before.json
"""
import json
import sys
import time
from collections import deque

import mujoco
import numpy as np

from vglb.behaviors.base import behavior_names, make_behavior
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.objects.catalogue import catalogue
from vglb.tasks import make_env
from vglb.tasks.tabletop import SUCCESS_DISTANCE

SHADOW = {"on": False}
_real_step = mujoco.mj_step


def _shadow_step(model, data, *nstep):
    """mujoco.mj_step, and the reflex's windowed estimate after each single physics step."""
    _real_step(model, data, *nstep)
    s = SHADOW
    if s["on"] and not nstep:
        a = s["adr"]
        f = data.sensordata[a:a + 3].tolist()
        w = s["win"]
        old = w.popleft()
        w.append(f)
        s["sum"] = [t + x - o for t, x, o in zip(s["sum"], f, old)]
        s["peak"] = max(s["peak"], max(abs(t) for t in s["sum"]) / len(w))


mujoco.mj_step = _shadow_step  # step_with_reflex reads mujoco.mj_step at each call


def main(out_path: str) -> None:
    rng = np.random.default_rng(7)
    configs = catalogue("grasp", "test")
    picks = [configs[int(i)] for i in rng.choice(len(configs), 30, replace=False)]
    names = behavior_names("grasp")
    env = make_env("grasp", split="test", control="pose", render_views=False)
    rows, t0 = [], time.time()
    for c in picks:
        for name in names:
            b = make_behavior("grasp", name)
            phases, dist, stops = [], [], []
            act, step = b.act, env.step

            def act_rec(state, _act=act):
                if not SHADOW["on"]:  # the episode's first action: the window starts empty, as the reflex's
                    n = env.reflex.n
                    SHADOW.update(on=True, adr=env.controller.contact_adr.start, win=deque([[0.0] * 3] * n),
                                  sum=[0.0] * 3, peak=0.0)
                a = _act(state)
                phases.append(getattr(b, "phase", ""))
                return a

            def step_rec(action, _step=step):
                out = _step(action)
                dist.append(out[4]["distance"])
                stops.append(out[4].get("guard_stop"))
                return out

            b.act, env.step = act_rec, step_rec
            SHADOW["on"] = False
            r = run_rollout(env, b, c, rollout_seed(c.id, name, 0))
            env.step = step
            SHADOW["on"] = False
            hold = 0
            for d in reversed(dist):
                if d > SUCCESS_DISTANCE:
                    break
                hold += 1
            stop = next((s for s in stops if s is not None), None)
            rows.append({"config": c.id, "category": c.category, "behavior": name, "success": r.success,
                         "reason": r.reason, "steps": r.steps, "guard_stop": stop,
                         "stop_step": next((k + 1 for k, s in enumerate(stops) if s is not None), None),
                         "last_phase": phases[-1] if phases else "", "peak_estimate": round(SHADOW["peak"], 3),
                         "max_external_force": r.physics["max_external_force"],
                         "blocked_note": bool(getattr(b, "notes", {}).get("blocked")),
                         "hold_steps": hold if r.success else None,
                         "carry_from": next((k + 1 for k, p in enumerate(phases) if p == "carry"), None)})
        print(c.id, f"{time.time() - t0:.0f} s", flush=True)
    json.dump(rows, open(out_path, "w"), indent=0)


if __name__ == "__main__":
    main(sys.argv[1])
