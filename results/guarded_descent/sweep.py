"""Which guarded descents touched the object without being stopped: for the given (config id,
behavior) pairs, the largest 40 ms mean contact force on the robot during the guarded part,
split into the part against the approach (what the guard reads) and the part across it.

    PYTHONPATH=<tree> .venv/bin/python results/guarded_descent/sweep.py ID/BEHAVIOR ...
"""
import sys

import numpy as np

from vglb.behaviors.base import make_behavior
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.objects.catalogue import catalogue
from vglb.tasks import make_env


def main(pairs: list[str]) -> None:
    by_id = {c.id: (i, c) for i, c in enumerate(catalogue("grasp", "test"))}
    env = make_env("grasp", split="test", control="pose", render_views=False)
    for pair in pairs:
        cid, name = pair.split("/")
        index, cfg = by_id[cid]
        b = make_behavior("grasp", name)
        along, across, step = [0.0], [0.0], env.step

        def watched(action, _step=step):
            out = _step(action)
            if b.guard is not None:  # the guarded part: the window's mean force on the robot
                r = env.reflex
                f = np.array(r.total) / r.n  # the force the robot exerts (the contact sensor's sign)
                a = np.asarray(b.approach)
                along.append(float(f @ a))
                across.append(float(np.linalg.norm(f - (f @ a) * a)))
            return out

        env.step = watched
        r = run_rollout(env, b, cfg, rollout_seed(cid, name, 0))
        env.step = step
        print(f"{index} {cid} {name}: {r.reason}, guard stop {env.guard_stop}, guarded part: "
              f"against the approach at most {max(along):.1f} N, across it {max(across):.1f} N")


if __name__ == "__main__":
    main(sys.argv[1:])
