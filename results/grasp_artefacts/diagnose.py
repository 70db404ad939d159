"""Where the grasp test labels' artefact successes come from: replay a seeded sample of them
(same config, behavior and rollout seed, so the same episode) and read, every control step,
the deepest fingertip penetration and the fingers' speed.

    .venv/bin/python results/grasp_artefacts/diagnose.py data/labels/w2/grasp_test --n 30

Writes sample.json beside this file (or --out) and prints one line per rollout. Run in a later
world, it replays the same episodes there.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import vglb.behaviors.rollout as rollout_module
from vglb.behaviors.base import make_behavior
from vglb.labels.dataset import load_labels, read_configs
from vglb.objects.catalogue import Config
from vglb.sim.physics import MAX_PENETRATION
from vglb.sim.robot import FINGER_SPEED
from vglb.tasks import cached_env
from vglb.world import WORLD_VERSION


def artefact_rollouts(labels: Path) -> list[dict]:
    """Every successful rollout of the labels deeper than MAX_PENETRATION, with its config."""
    manifest, rows = load_labels(labels)
    configs = {c["id"]: c for c in read_configs(labels, manifest)}
    out = []
    for row in rows:
        for phys, reason, seed in zip(json.loads(row["physics"]), row["reasons"], row["seeds"]):
            if reason == "success" and phys["max_penetration"] > MAX_PENETRATION:
                out.append({"config": configs[row["config_id"]], "behavior": row["behavior"], "seed": seed,
                            "labelled_penetration": phys["max_penetration"]})
    return out


def replay(item: dict) -> dict:
    """The episode again, with the per-step readings the labels do not keep."""
    cfg = Config.from_dict(item["config"])
    env = cached_env("grasp", cfg.split)
    steps = []
    update = rollout_module.EpisodeMonitor.update

    def reading(monitor, r, lifted):
        steps.append((r["penetration"], lifted, float(np.abs(env.data.qvel[env.controller.finger_qadr]).max())))
        update(monitor, r, lifted)
    rollout_module.EpisodeMonitor.update = reading
    try:
        r = rollout_module.run_rollout(env, make_behavior("grasp", item["behavior"]), cfg, item["seed"], early_end=True)
    finally:
        rollout_module.EpisodeMonitor.update = update
    pen = np.array([s[0] for s in steps])
    k = int(pen.argmax())
    lifted = [s[0] for s in steps if s[1]]
    return {"category": cfg.category, "behavior": item["behavior"], "reason": r.reason,
            "max_penetration_mm": round(1e3 * float(pen.max()), 2),
            "steps_deeper": int((pen > MAX_PENETRATION).sum()), "deepest_step": k, "deepest_while_lifted": steps[k][1],
            "finger_speed_at_deepest_m_s": round(steps[k][2], 3),
            "median_penetration_lifted_mm": round(1e3 * float(np.median(lifted)), 2) if lifted else None}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("labels", type=Path)
    ap.add_argument("--n", type=int, default=30)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("sample.json"))
    args = ap.parse_args()
    items = artefact_rollouts(args.labels)
    pick = np.random.default_rng(args.seed).choice(len(items), min(args.n, len(items)), replace=False)
    rows = []
    for i in pick:
        row = replay(items[int(i)])
        row["labelled_penetration_mm"] = round(1e3 * items[int(i)]["labelled_penetration"], 2)
        rows.append(row)
        print(json.dumps(row))
    summary = {"world": WORLD_VERSION, "artefact_successes": len(items), "sample": len(rows), "seed": args.seed,
               "replayed_same_outcome": sum(r["reason"] == "success" for r in rows),
               "deeper_for_one_control_step_only": sum(r["steps_deeper"] == 1 for r in rows),
               "deepest_before_lift": sum(not r["deepest_while_lifted"] for r in rows),
               "fingers_faster_than_hand_at_deepest": sum(r["finger_speed_at_deepest_m_s"] > FINGER_SPEED for r in rows),
               "fingers_faster_than_twice_hand_at_deepest": sum(r["finger_speed_at_deepest_m_s"] > 2 * FINGER_SPEED
                                                                for r in rows),
               "finger_speed_limit_m_s": FINGER_SPEED}
    print(json.dumps(summary))
    args.out.write_text(json.dumps({"labels": str(args.labels), "summary": summary, "rollouts": rows}, indent=1) + "\n")


if __name__ == "__main__":
    main()
