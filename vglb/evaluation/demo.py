"""The main job (`make demo`): unseen test objects on the table, seen from the paper's views
and from random views, and one behavior-free rollout on video.

Until the selector exists, no behavior of the library runs: the rollout's actions are a
noisy proportional reach toward a point just above the object, then a descent, so the video
shows the arm, its controller and the contact physics, nothing learned.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from vglb.evaluation.media import views_sheet, write_image, write_video
from vglb.objects.catalogue import catalogue
from vglb.sim.camera import paper_views, sample_views
from vglb.tasks import MAX_EPISODE_STEPS
from vglb.tasks.tabletop import GraspEnv


def run_demo(out: Path, seed: int = 0, n_objects: int = 3, size: int = 128) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    configs = catalogue("grasp", "test")
    picks = [configs[int(i)] for i in rng.choice(len(configs), n_objects, replace=False)]
    env = GraspEnv(split="test", image_size=size, render_views=False, render_mode="rgb_array")
    written = {"objects": [], "seed": seed}
    for k, cfg in enumerate(picks):
        env.reset(seed=seed, options={"config": cfg})
        sheet_paper = views_sheet(env.observe_views(paper_views()))
        sheet_random = views_sheet(env.observe_views(sample_views(rng, 5)))
        pic = write_image(out / f"object{k}_{cfg.category}_views.png",
                          np.concatenate([sheet_paper, np.full((6, sheet_paper.shape[1], 3), 255, np.uint8),
                                          sheet_random], 0))
        written["objects"].append({"config_id": cfg.id, "category": cfg.category, "picture": pic.name,
                                   "config": cfg.to_dict()})
    cfg = picks[0]
    obs, info = env.reset(seed=seed, options={"config": cfg})
    frames = [env.render()]
    for t in range(MAX_EPISODE_STEPS["grasp"] // 2):
        s = obs["state"]
        above = s[0:3] + np.array([0.0, 0.0, 0.12 if t < 35 else 0.0])
        delta = (above - s[10:13]) / 0.05
        action = np.append(np.clip(delta + rng.normal(0, 0.3, 3), -1, 1), 1.0 if t < 50 else -1.0)
        obs, reward, terminated, truncated, info = env.step(action)
        frames.append(env.render())
        if terminated:
            break
    video = write_video(out / "rollout.mp4", frames, fps=env.metadata["render_fps"])
    written["rollout"] = {"video": video.name, "config_id": cfg.id, "steps": len(frames) - 1,
                          "failure": info["failure"], "is_success": info["is_success"]}
    (out / "demo.json").write_text(json.dumps(written, indent=1))
    env.close()
    return written
