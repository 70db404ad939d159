"""The main job (`make demo`), for each task: unseen test objects, observed from random
cameras, a behavior chosen for each by the task's shipped (pretrained) selector and executed in
the simulator; the evaluation report with rollout videos, and pictures of what the cameras saw.

No labels are read: the demo shows the selector (and, beside it, the best fixed behavior on
the training labels and a random one) on objects it never saw. The full measured table is
`vglb evaluate` on the whole test split (README).
"""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np

from vglb.errors import VglbError
from vglb.evaluation.evaluate import EvaluateJob, evaluate
from vglb.evaluation.media import views_sheet, write_image
from vglb.evaluation.protocols import protocol_views
from vglb.jobs import Runner
from vglb.objects.catalogue import catalogue
from vglb.behaviors.base import behavior_names
from vglb.paths import check_output_dir, claim_output_dir, dir_owner, output_lock
from vglb.selector.checkpoint import load_checkpoint, pretrained_selector
from vglb.tasks import make_env


def run_demo(out: Path, seed: int = 0, n_objects: int = 6, selector=None, workers: int | None = None,
             task: str = "grasp") -> dict:
    """The demo of one task into `out` (the CLI's OUT/<task>). Every input is checked before
    anything is made; only the evaluation this demo made before is replaced."""
    out = Path(out)
    configs = catalogue(task, "test")
    if not 1 <= n_objects <= len(configs):
        raise VglbError(f"--objects must be 1..{len(configs)}, got {n_objects}")
    selector = Path(selector) if selector else pretrained_selector(task)
    load_checkpoint(selector, task=task, behaviors=behavior_names(task))  # a bad --selector: before any change
    run_dir = out / f"evaluation_seed{seed}"
    check_output_dir(run_dir, "evaluation", nested_ok=True)
    claim_output_dir(out, "demo")
    indices = sorted(int(i) for i in np.random.default_rng(seed).choice(len(configs), n_objects, replace=False))
    # The command that makes this: the CLI writes each task's demo under DIR/TASK (out is that).
    command = f"vglb demo --task {task} --out {out.parent} --seed {seed} --objects {n_objects}" + (
        f" --selector {selector}" if selector else "")
    with output_lock(out, "demo"):
        if dir_owner(run_dir) == "evaluation":  # this demo's earlier run: a demo starts afresh (the selector may have changed)
            shutil.rmtree(run_dir)
        results = evaluate(EvaluateJob(out=str(run_dir), selectors={"selector_3d": str(selector)}, indices=indices,
                                       protocols=("random",), videos=2, runner=Runner(workers=workers), task=task,
                                       command=command),
                           progress=False)
        env = make_env(task, split="test", render_views=False)
        pictures = []
        for i in indices[:3]:  # what the selector's cameras saw
            cfg = configs[i]
            env.reset(seed=0, options={"config": cfg})
            pic = write_image(out / f"views_{cfg.category}_{cfg.id}.png",
                              views_sheet(env.observe_views(protocol_views("random", cfg.id, 3, cfg.camera_views()[0].lookat))))
            pictures.append(pic.name)
        env.close()
        summary = {"task": task, "seed": seed, "selector": str(selector), "configs": [configs[i].id for i in indices],
                   "report": str((run_dir / "report.md").relative_to(out)), "pictures": pictures,
                   "success": {n: m["success_rate"] for n, m in results["methods"].items()},
                   "videos": [str(Path(run_dir.name) / v["video"]) for v in results["videos"]]}
        (out / "demo.json").write_text(json.dumps(summary, indent=1))
    return summary
