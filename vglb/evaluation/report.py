"""The evaluation report: Markdown tables, the t-SNE figure of the object codes (supplement
A.5) and rollout videos of the 3D selector's successes and failures."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from vglb.behaviors.base import make_behavior
from vglb.behaviors.rollout import run_rollout
from vglb.evaluation.media import write_video
from vglb.paths import atomic_path
from vglb.perception.views import View
from vglb.tasks import make_env

# The paper's figures for the same rows (its supplement, Tables 1 and 3), per task.
PAPER = {"grasp": {"selector_3d": 0.78, "top_grasps_only": 0.67, "dexnet": 0.72, "graspnet_6dof": 0.36},
         "push": {"abstract_3d": 0.83, "abstract_3d_rl": 0.83, "abstract_3d_image": 0.70, "abstract_3d_image_front": 0.75}}
ROW_ORDER = ("selector_3d", "selector_2d", "top_grasps_only", "oracle", "best_fixed", "random", "dexnet",
             "graspnet_6dof", "abstract_3d", "abstract_3d_rl",
             "abstract_3d_image", "abstract_3d_image_front", "contextual_3d")


def tsne(x: np.ndarray, perplexity: float = 20.0, iters: int = 1000, seed: int = 0) -> np.ndarray:
    """2-D t-SNE embedding of the rows of x (exact: fine for a few hundred points)."""
    x = np.asarray(x, float)
    n = len(x)
    d2 = np.square(x[:, None] - x[None]).sum(-1)
    perplexity = min(perplexity, (n - 1) / 3)
    p = np.zeros((n, n))
    target = np.log(perplexity)
    for i in range(n):  # binary search of each point's kernel width for the perplexity
        lo, hi, beta = 0.0, np.inf, 1.0
        di = np.delete(d2[i], i)
        for _ in range(60):
            w = np.exp(-(di - di.min()) * beta)
            pi = w / w.sum()
            h = -np.sum(pi * np.log(np.maximum(pi, 1e-12)))
            if abs(h - target) < 1e-5:
                break
            if h > target:
                lo, beta = beta, beta * 2 if hi == np.inf else (beta + hi) / 2
            else:
                hi, beta = beta, (beta + lo) / 2
        p[i, np.arange(n) != i] = pi
    p = (p + p.T) / (2 * n)
    p = np.maximum(p, 1e-12)
    rng = np.random.default_rng(seed)
    y = rng.normal(0, 1e-4, (n, 2))
    vel, gains = np.zeros_like(y), np.ones_like(y)
    lr = max(n / 12.0 / 4.0, 50.0)  # the usual 'auto' step for this exaggeration
    for t in range(iters):
        exag = 12.0 if t < 250 else 1.0
        num = 1.0 / (1.0 + np.square(y[:, None] - y[None]).sum(-1))
        np.fill_diagonal(num, 0.0)
        q = np.maximum(num / num.sum(), 1e-12)
        grad = 4 * (((exag * p - q) * num)[:, :, None] * (y[:, None] - y[None])).sum(1)
        gains = np.where(np.sign(grad) != np.sign(vel), gains + 0.2, gains * 0.8).clip(0.01)
        vel = (0.5 if t < 250 else 0.8) * vel - lr * gains * grad
        y = y + vel
        y -= y.mean(0)
    return y


def tsne_figure(path: Path, codes: np.ndarray, colour_by: list[str], categories: list[str], title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    y = tsne(codes)
    groups = sorted(set(colour_by), key=lambda g: (g == "none", g))
    grey = (0.75, 0.75, 0.75)
    palette = [c for i, c in enumerate(plt.get_cmap("tab20").colors) if i not in (14, 15)]  # no greys: grey is "none"
    palette += list(plt.get_cmap("tab20b").colors)
    markers = {c: m for c, m in zip(sorted(set(categories)), "os^vD<>pP*Xhd")}
    fig, ax = plt.subplots(figsize=(9, 7), dpi=110)
    for k, g in enumerate(groups):
        colour = grey if g == "none" else palette[k % len(palette)]
        for cat in sorted(set(categories)):
            sel = [i for i, (b, c) in enumerate(zip(colour_by, categories)) if b == g and c == cat]
            if sel:
                ax.scatter(y[sel, 0], y[sel, 1], s=28, color=colour, marker=markers[cat], edgecolors="k",
                           linewidths=0.3)
    handles = [plt.Line2D([], [], ls="", marker="o", color=grey if g == "none" else palette[k % len(palette)],
                          label=g) for k, g in enumerate(groups)]
    handles += [plt.Line2D([], [], ls="", marker=m, color="k", mfc="none", label=c) for c, m in markers.items()]
    ax.legend(handles=handles, fontsize=6, loc="center left", bbox_to_anchor=(1.0, 0.5), frameon=False)
    import textwrap

    ax.set_title("\n".join(textwrap.wrap(title, 90)), fontsize=9)
    ax.set_xticks([])
    ax.set_yticks([])
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return path


def _spread(rows: list[dict], n: int) -> list[dict]:
    """n rows, one per category first (in order of appearance), then the rest in order."""
    first, seen = [], set()
    for r in rows:
        if r["category"] not in seen:
            seen.add(r["category"])
            first.append(r)
    return (first + [r for r in rows if r not in first])[:n]


def rollout_videos(out: Path, rows: list[dict], configs: list, n: int, image_size: int, source: str) -> list[dict]:
    """Re-run n of the 3D selector's successes and n failures, of different categories where
    there are (same seeds, same cameras: the same episodes), with a video camera."""
    by_id = {c.id: c for c in configs}
    picks = _spread([r for r in rows if r["methods"]["selector_3d"]["success"]], n)
    picks += _spread([r for r in rows if not r["methods"]["selector_3d"]["success"]
                      and r["methods"]["selector_3d"]["behavior"] is not None], n)
    written, envs = [], {}
    for r in picks:
        cfg = by_id[r["config_id"]]
        m = r["methods"]["selector_3d"]
        if (cfg.task, cfg.split) not in envs:
            envs[cfg.task, cfg.split] = make_env(
                cfg.task, split=cfg.split, control="pose", render_views=False, image_size=image_size, render_mode="rgb_array")
        frames: list = []
        res = run_rollout(envs[cfg.task, cfg.split], make_behavior(cfg.task, m["behavior"]), cfg, m["seed"],
                          source=source, views=[View.from_dict(v) for v in r["views"]], frames=frames)

        name = f"videos/{'success' if res.success else 'failure'}_{cfg.category}_{cfg.id}.mp4"
        write_video(out / name, frames)
        written.append({"video": name, "config_id": cfg.id, "category": cfg.category, "behavior": m["behavior"],
                        "success": res.success, "reason": res.reason,
                        "same_as_evaluated": res.success == m["success"] and res.reason == m["reason"]})
    for env in envs.values():
        env.close()
    return written


def write_report(out: Path, results: dict, records: list[dict], configs: list, videos: int = 2,
                 image_size: int = 128) -> None:
    main = results["views"]["main_protocol"]
    rows = [r for r in records if r["protocol"] == main and r["config_id"] in {c.id for c in configs}]
    figure = None
    if len(rows) >= 10 and all("selector_3d" in r["codes"] for r in rows):
        codes = np.array([r["codes"]["selector_3d"] for r in rows])
        if "oracle" in rows[0]["methods"]:  # colour: the best behavior in hindsight (none: nothing succeeds)
            colour = [r["methods"]["oracle"]["behavior"] if r["methods"]["oracle"].get("offline", 0) > 0 else "none"
                      for r in rows]
            how = "best behavior per config (test labels; grey: none succeeds)"
        else:
            colour, how = [r["methods"]["selector_3d"]["behavior"] for r in rows], "behavior the selector chose"
        figure = tsne_figure(out / "tsne_codes.png", codes, colour, [r["category"] for r in rows],
                             f"t-SNE of the 3D selector's codes of {len(rows)} test configs, coloured by {how}; "
                             "marker: category")
    # the videos are the 3D selector's episodes (none in a --policies-only run)
    selected = bool(rows) and "selector_3d" in rows[0]["methods"]
    vids = rollout_videos(out, rows, configs, videos, image_size, results["state_source"]) if videos and selected else []
    results["videos"] = vids
    if figure:
        results["tsne_figure"] = figure.name
    text = render_markdown(results)
    with atomic_path(out / "report.md") as tmp:
        Path(tmp).write_text(text)


def _describe(protocol: dict) -> str:
    if "views" in protocol:
        return "one camera: " + ", ".join(f"azimuth {v['azimuth']:g}, elevation {v['elevation']:g} deg, "
                                          f"distance {v['distance']:g} m" for v in protocol["views"])
    r = protocol.get("ranges", {})
    sides = " (either side)" if protocol.get("azimuth_sides") == "both" else ""
    return (f"{protocol.get('n_views')} random cameras, azimuth {r['azimuth'][0]:g}..{r['azimuth'][1]:g} deg{sides}, "
            f"elevation {r['elevation'][0]:g}..{r['elevation'][1]:g} deg, "
            f"distance {r['distance'][0]:g}..{r['distance'][1]:g} m")


def _fmt_ci(m: dict) -> str:
    return f"{m['success_rate']:.3f} [{m['ci95'][0]:.2f}, {m['ci95'][1]:.2f}]"


def render_markdown(results: dict) -> str:
    L = [f"# Evaluation: {results['task']} / {results['split']}, {results['n_configs']} configs, executed in simulation",
         "", f"State of the object for the behaviors: `{results['state_source']}`"
         + (" (from the same cameras the selector sees)" if results["state_source"] == "multiview" else
            " (the simulator's, closed loop; selectors and image policies see only the cameras)")
         + (f". Best fixed behavior: `{results['best_fixed_behavior']}`, the best on "
            f"{results.get('best_fixed_from', 'the training labels')}." if results["best_fixed_behavior"] else "."), ""]
    # The paper's figures belong beside a run on its protocol: the catalogue's test split, random views.
    on_paper_protocol = results.get("objects", "catalogue") == "catalogue" and results["split"] == "test"
    if results.get("command"):
        L += ["Command:", "", f"    {results['command']}", ""]
    for p, block in results["protocols"].items():
        L += [f"## Views: `{p}`, {_describe(results['views']['protocols'].get(p, {}))} ({block['n_configs']} configs)", "",
              "| method | executed success [95% CI] | offline (labelled) | of oracle | paper |",
              "|---|---|---|---|---|"]
        names = [n for n in ROW_ORDER if n in block["methods"]] + [n for n in block["methods"] if n not in ROW_ORDER]
        for n in names:
            m = block["methods"][n]
            paper = PAPER.get(results["task"], {}).get(n, "") if p == "random" and on_paper_protocol else ""
            L.append(f"| {n} | {_fmt_ci(m)} | {m.get('offline_success', '')} | {m.get('fraction_of_oracle', '')} "
                     f"| {paper} |")
        above = [n for n in names if n != "oracle" and "oracle" in block["methods"]
                 and block["methods"][n]["success_rate"] > block["methods"]["oracle"]["success_rate"]]
        if above:
            L += ["", f"{', '.join(above)} executed above the oracle here. The oracle is one try of the behavior "
                  "with the best test label (a rate over a few seeded rollouts), not the best outcome of this run: "
                  "a behavior labelled 0 can still succeed with another seed, and where no behavior's label is "
                  "above 0 the oracle takes the one most robust on similar training objects (oracle_choice)."]
        paired = block.get("paired_vs_selector_3d", {})
        if paired:
            L += ["", "Paired against selector_3d on the same configs (configs only selector_3d solves / only the "
                  "other / exact McNemar p): " + "; ".join(
                      f"{n} {v['only_selector_3d']}/{v[f'only_{n}']}/p={v['p_value']:.3g}" for n, v in paired.items())]
        L.append("")
    main = results["methods"]
    cats = sorted({c for m in main.values() for c in m["per_category"]})
    names = [n for n in ROW_ORDER if n in main] + [n for n in main if n not in ROW_ORDER]
    L += [f"## Per category (views `{results['views']['main_protocol']}`), executed success", "",
          "| method | " + " | ".join(f"{c} ({main[names[0]]['per_category'][c]['n_configs']})" for c in cats) + " |",
          "|---|" + "---|" * len(cats)]
    for n in names:
        L.append(f"| {n} | " + " | ".join(f"{main[n]['per_category'][c]['success_rate']:.2f}" for c in cats) + " |")
    L.append("")
    timed = [n for n in names if "decision_ms_median" in main[n]]
    if timed:  # a selector's forward pass, a planner's whole plan (its cameras to its grasp)
        L += ["Decision time per config, median: " + ", ".join(f"{n} {main[n]['decision_ms_median']:.0f} ms"
                                                             for n in timed) + " (this machine, one worker each).", ""]
    L += ["## Outcomes (views `" + results["views"]["main_protocol"] + "`)", ""]
    for n in names:
        L.append(f"- {n}: " + ", ".join(f"{k} {v}" for k, v in main[n]["outcomes"].items()))
    L.append("")
    retried = {n: main[n] for n in names if "retry" in main[n]}
    if retried:
        L += [f"## Trying again (views `{results['views']['main_protocol']}`)", "",
              "After a failure the scene is recovered (the hand opens, the arm goes home, the object rests where "
              "it fell), seen again by the same cameras, and the selector chooses its best-scored behavior of the "
              "new view not yet tried there (blind); beside it, where the checkpoint has the evidence, the informed "
              "retry adds what the failed tries showed (which behavior failed and how, weighed on the training "
              "labels; `vglb.selector.retry`). Success within k tries:", ""]
        for n, m in retried.items():
            oracle = main.get("oracle", {}).get("success_rate")
            within = lambda r: ", ".join(f"{k}: {v:.3f}" for k, v in r.items())  # noqa: E731
            L.append(f"- {n}: " + within(m["retry"])
                     + (f"; informed {within(m['retry_informed'])}" if "retry_informed" in m else "")
                     + (f" (oracle, one try: {oracle:.3f})" if oracle is not None else "")
                     + f"; first failures replayed to the same outcome: {m['retry_replayed_same']:.2f}")
            if "retry_informed_vs_blind" in m:
                v = m["retry_informed_vs_blind"]
                L.append(f"  - of {v['first_failures']} first failures: the second choice differs on "
                         f"{v['second_choice_differs']}; solved within {len(m['retry'])} tries only informed "
                         f"{v['only_informed']}, only blind {v['only_blind']}")
        L.append("")
    calibrated = {n: main[n]["calibration"] for n in names if "calibration" in main[n]}
    if calibrated:
        L += [f"## Calibration (views `{results['views']['main_protocol']}`)", "",
              "The selector's calibrated probability that its choice succeeds (a temperature, then the chosen "
              "behavior's isotonic map where the checkpoint has one, both fitted on held-out training meshes) "
              "against the executed outcome: expected calibration error (ECE), the reliability "
              "bins, and the risk-coverage curve (acting only at or above a probability).", ""]
        for n, c in calibrated.items():
            L.append(f"- {n}: ECE {c['ece']:.3f}, mean probability {c['mean_probability']:.3f}, executed "
                     f"{main[n]['success_rate']:.3f}"
                     + (f"; abstaining below {c['abstain']['below']:g}: acts on {c['abstain']['coverage']:.2f} "
                        f"of the configs, success there {c['abstain']['success_rate_acted']}" if "abstain" in c else ""))
            L.append("  - reliability (bin: n, mean probability, success): " + "; ".join(
                f"{b['lo']:.1f}-{b['hi']:.1f}: {b['n']}, {b['mean_probability']:.2f}, {b['success_rate']:.2f}"
                for b in c["reliability"]))
            curve = c["risk_coverage"]
            picks = sorted({min(range(len(curve)), key=lambda i: abs(curve[i]["coverage"] - q))
                            for q in (0.1, 0.25, 0.5, 0.75, 1.0)})
            L.append("  - risk-coverage (coverage: success, at probability >=): " + "; ".join(
                f"{curve[i]['coverage']:.2f}: {curve[i]['success_rate']:.2f} (>= {curve[i]['threshold']:.2f})"
                for i in picks))
        L.append("")
    if results.get("table3"):
        L += ["## Single view vs multi-view (supplement Table 3 protocol)", "",
              "| training views | testing views | method | success [95% CI] |", "|---|---|---|---|"]
        for k, v in results["table3"].items():
            _, tr, _, te = k.split(":")[-1].split("_")
            L.append(f"| {tr} | {te} | {v['method']} | {v['success_rate']:.3f} [{v['ci95'][0]:.2f}, {v['ci95'][1]:.2f}] |")
        L.append("")
    if results.get("view_invariance"):
        L += ["## View invariance of the object code", "",
              "Mean distance between one config's codes under two camera protocols, over the mean distance "
              "between different configs' codes (0: fully invariant; about 1: the cameras matter as much as "
              "the object); how often the selector chooses the same behavior for a config under both; how "
              "often its two choices agree in label rate (both at least 0.8 or both below); and its executed "
              "success under each.", "",
              "| selector: protocols | same object | different objects | ratio | same choice | label agreement "
              "| success (each) |", "|---|---|---|---|---|---|---|"]
        for k, v in results["view_invariance"].items():
            cells = [f"{v[c]:.3f}" if c in v else "" for c in ("same_object", "different_objects", "ratio")]
            cells += [f"{v[c]:.2f}" if c in v else "" for c in ("same_choice", "label_agreement")]
            cells.append(" / ".join(f"{x:.3f}" for x in v.get("success", {}).values()))
            L.append(f"| {k} | " + " | ".join(cells) + " |")
        L.append("")
    if results.get("tsne_figure"):
        L += ["## Object codes", "", f"![t-SNE of the object codes]({results['tsne_figure']})", ""]
    if results.get("videos"):
        L += ["## Rollout videos (3D selector)", ""]
        for v in results["videos"]:
            L.append(f"- [{v['video']}]({v['video']}): {v['category']}, `{v['behavior']}`, {v['reason']}"
                     + ("" if v["same_as_evaluated"] else " (differs from the evaluated rollout!)"))
        L.append("")
    return "\n".join(L)
