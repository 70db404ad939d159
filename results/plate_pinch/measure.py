"""Seeded rollouts of grasp behaviors on plates (issue 42's under-rim pinch, g41).

One rollout per (config, behavior) with rollout_seed(config.id, name, 0), control="pose",
full length, as tests/test_behaviors.py and results/guarded_descent/measure.py run them.

    .venv/bin/python results/plate_pinch/measure.py OUT.json SPLIT SOURCE BEHAVIOR [BEHAVIOR ...]
        [--configs plate|nonplate]

SPLIT: train or test; SOURCE: ground_truth or multiview. `plate` (default): every plate config
of the split; `nonplate`: the first config of each other category of the split, upright.
Per rollout: config, flip, behavior, source, success, reason, steps, guard stop force, max
lift, artefact, the behavior's last phase and its notes.
"""
import json
import sys
import time

from vglb.behaviors.base import make_behavior
from vglb.behaviors.rollout import rollout_seed, run_rollout
from vglb.objects.catalogue import catalogue
from vglb.tasks.tabletop import GraspEnv


def configs(split: str, which: str) -> list:
    cs = catalogue("grasp", split)
    if which == "plate":
        return [c for c in cs if c.category == "plate"]
    seen, out = set(), []
    for c in cs:
        if c.category != "plate" and c.category not in seen and c.flip == "none":
            seen.add(c.category)
            out.append(c)
    return out


def main(out_path: str, split: str, source: str, names: list, which: str = "plate") -> None:
    env = GraspEnv(split=split, control="pose", render_views=source == "multiview")
    rows, t0 = [], time.time()
    for c in configs(split, which):
        for name in names:
            b = make_behavior("grasp", name)
            stops = []
            step = env.step

            def step_rec(action, _step=step):
                out = _step(action)
                stops.append(out[4].get("guard_stop"))
                return out

            env.step = step_rec
            r = run_rollout(env, b, c, rollout_seed(c.id, name, 0), source=source)
            env.step = step
            rows.append({"config": c.id, "category": c.category, "flip": c.flip, "behavior": name, "source": source,
                         "success": r.success, "reason": r.reason, "steps": r.steps,
                         "guard_stop": next((s for s in stops if s is not None), None),
                         "max_lift": round(r.max_lift, 4), "artefact": r.artefact,
                         "final_distance": round(r.final_distance, 4),
                         "last_phase": getattr(b, "phase", ""), "notes": getattr(b, "notes", {}),
                         "plan": getattr(b, "plan_kind", None)})
            print(c.id, c.category, c.flip, name, r.reason, f"lift {r.max_lift:.3f}", f"{time.time() - t0:.0f} s",
                  flush=True)
    env.close()
    json.dump(rows, open(out_path, "w"), indent=0)


if __name__ == "__main__":
    args = sys.argv[1:]
    which = "plate"
    if "--configs" in args:
        k = args.index("--configs")
        which = args[k + 1]
        del args[k:k + 2]
    main(args[0], args[1], args[2], args[3:], which)
