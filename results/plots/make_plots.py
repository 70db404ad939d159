"""The figures of results/plots/, drawn from committed result files only:

    .venv/bin/python results/plots/make_plots.py
    .venv/bin/python results/plots/make_plots.py --reliability results/eval_grasp_test_xl520ec/results.json

The first writes every PNG beside this file; the second draws only the reliability figure of
another evaluation's results.json (as reliability_<run folder>.png). Each figure is one
function that reads its own file, so any one can be redrawn alone.
"""
import argparse
import importlib.util
import json
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

HERE = Path(__file__).resolve().parent
RESULTS = HERE.parent
SIZE, DPI = (8, 5), 100  # 800 x 500 px
# Large type: the README shows the figures at about half size.
plt.rcParams.update({"font.size": 12, "axes.titlesize": 13, "axes.labelsize": 12, "legend.fontsize": 10,
                     "axes.grid": True, "grid.alpha": 0.3})
# One colour per method in every figure; methods not named here take the rest of tab10 in turn.
COLORS = {"selector_3d": "tab:blue", "cons": "tab:olive", "seed1": "navy", "dexnet": "tab:pink", "selector_2d": "tab:cyan", "oracle": "0.35", "best_fixed": "tab:orange",
          "random": "0.75", "abstract_3d": "tab:green", "abstract_3d_image": "tab:purple",
          "contextual_3d": "tab:brown", "abstract_3d_rl": "tab:red"}


def save(fig, name: str) -> None:
    # No metadata: the same inputs give the same bytes.
    fig.savefig(HERE / name, dpi=DPI, metadata={"Software": None})
    plt.close(fig)
    print(f"wrote {HERE / name}")


def grasp_learning_curve() -> None:
    """Offline selected success on the 220 test configs' labels against train-xl meshes, read
    from the training logs by results/selector_learning_curve/table.py's point()."""
    spec = importlib.util.spec_from_file_location("table", RESULTS / "selector_learning_curve" / "table.py")
    table = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(table)
    rows = []
    for log in (RESULTS / "selector_learning_curve").glob("xl*_sel3d.log"):
        # xl520e_sel3d.log: the 520 train-xl meshes plus 100 of train-everyday ("e").
        meshes, everyday = re.match(r"xl(\d+)(e?)_", log.name).groups()
        rows.append({"meshes": int(meshes), "everyday": bool(everyday), **table.point(log)})
    rows.sort(key=lambda r: (r["meshes"], r["everyday"]))
    xl = [r for r in rows if not r["everyday"]]
    fig, ax = plt.subplots(figsize=SIZE)
    ax.plot([r["meshes"] for r in xl], [r["test_selected_success"] for r in xl], "o-", color=COLORS["selector_3d"],
            lw=2, ms=8, label="3D selector (offline, test labels)")
    for r in xl:
        ax.annotate(f"{r['test_selected_success']:.3f}", (r["meshes"], r["test_selected_success"]),
                    textcoords="offset points", xytext=(0, 10), ha="center")
    for r in (r for r in rows if r["everyday"]):
        # At its total of meshes (configs), unjoined: the extra 100 are another split's kinds.
        ax.plot([r["configs"]], [r["test_selected_success"]], "D", color="tab:green", ms=8,
                label=f"{r['meshes']} train-xl + {r['configs'] - r['meshes']} train-everyday")
        ax.annotate(f"{r['test_selected_success']:.3f}", (r["configs"], r["test_selected_success"]),
                    textcoords="offset points", xytext=(0, -20), ha="center", color="tab:green")
    # Oracle and best fixed are properties of the test labels: one value for every point.
    oracle, fixed = rows[-1]["test_oracle"], rows[-1]["test_best_fixed"]
    ax.axhline(oracle, color=COLORS["oracle"], ls="--", label=f"oracle on these labels ({oracle:.3f})")
    ax.axhline(fixed, color=COLORS["best_fixed"], ls=":", lw=2, label=f"best fixed grasp ({fixed:.3f})")
    ax.set_xscale("log", base=2)
    ax.set_xticks([r["meshes"] for r in xl], [str(r["meshes"]) for r in xl])
    ax.minorticks_off()
    ax.set_ylim(0.3, 0.6)
    ax.set_xlabel("training meshes (= configs; log scale)")
    ax.set_ylabel("selected success (offline)")
    ax.set_title("Grasp selector's learning curve (220 test configs' labels)")
    ax.legend(loc="upper left", bbox_to_anchor=(0, 0.83))  # between the oracle line and the points
    fig.tight_layout()
    save(fig, "grasp_learning_curve.png")


def grasp_reliability(path: Path = RESULTS / "eval_grasp_test_w5_sel" / "results.json",
                      name: str = "grasp_reliability.png", method: str = "selector_3d") -> None:
    """Reliability diagram and risk-coverage curve of a selector's calibrated probability against
    the executed outcome, random-view protocol (`methods`), from any evaluation's results.json."""
    result = json.loads(Path(path).read_text())
    m = result["methods"][method]
    cal = m["calibration"]
    fig, (left, right) = plt.subplots(1, 2, figsize=SIZE)
    for b in cal["reliability"]:  # one bar per non-empty bin, its observed success rate
        left.bar(b["lo"], b["success_rate"], width=b["hi"] - b["lo"], align="edge", color=COLORS[method],
                 alpha=0.35, edgecolor=COLORS[method])
        # Its number of configs at the bar's foot, clear of the dot at the top.
        left.text((b["lo"] + b["hi"]) / 2, 0.02, str(b["n"]), ha="center", va="bottom", fontsize=10)
    left.plot([b["mean_probability"] for b in cal["reliability"]], [b["success_rate"] for b in cal["reliability"]],
              "o", color=COLORS[method], label="bin's mean probability")
    left.add_patch(plt.Rectangle((0, 0), 0, 0, color=COLORS[method], alpha=0.35, label="bin (number: configs)"))
    left.plot([0, 1], [0, 1], "k--", lw=1, label="perfect calibration")
    left.set(xlim=(0, 1.02), ylim=(0, 1.08), xlabel="predicted success probability", ylabel="executed success rate",
             title=f"Reliability (ECE {cal['ece']:.3f})")
    left.legend(loc="upper left")
    curve = cal["risk_coverage"]
    right.plot([p["coverage"] for p in curve], [p["success_rate"] for p in curve], "o-", ms=4, color=COLORS[method])
    right.axhline(m["success_rate"], color="0.4", ls="--", label=f"acting on all ({m['success_rate']:.3f})")
    right.set(xlim=(0, 1.02), ylim=(0, 1.05), xlabel="coverage (fraction of configs acted on)",
              ylabel="success where p >= threshold",
              title="Risk-coverage")
    right.legend(loc="lower left")
    fig.suptitle(f"{result['task']} {method}, {m['n_configs']} {result['split']} configs, random views: "
                 f"{Path(path).parent.name}")
    fig.tight_layout()
    save(fig, name)


def per_category(task: str, path: Path, only: tuple | None = None) -> None:
    """Grouped bars: executed success per category of every method in the run (random views),
    or of the methods `only` names (a run of ten methods is unreadable as bars)."""
    result = json.loads(Path(path).read_text())
    methods = {k: v for k, v in result["methods"].items() if only is None or k in only}
    cats = list(next(iter(methods.values()))["per_category"])
    n = {c: methods[next(iter(methods))]["per_category"][c]["n_configs"] for c in cats}
    fig, ax = plt.subplots(figsize=SIZE)
    width = 0.85 / len(methods)
    spare = iter(c for c in plt.get_cmap("tab10").colors if c not in COLORS.values())
    for i, (name, m) in enumerate(methods.items()):
        xs = [j + (i - (len(methods) - 1) / 2) * width for j in range(len(cats))]
        ax.bar(xs, [m["per_category"][c]["success_rate"] for c in cats], width,
               color=COLORS.get(name) or next(spare), label=f"{name} ({m['success_rate']:.2f})")
    ax.set_xticks(range(len(cats)), [f"{c.replace('_', ' ')} ({n[c]})" for c in cats],
                  rotation=35 if len(cats) > 6 else 0, ha="right" if len(cats) > 6 else "center")
    ax.set_ylim(0, 1.02)
    ax.grid(axis="x", visible=False)
    ax.set_xlabel("category (configs)")
    ax.set_ylabel("executed success rate")
    fig.suptitle(f"{task.capitalize()}: success per category, {result['n_configs']} {result['split']} configs, "
                 f"random views")
    # Under the title, above the axes, so no bar is hidden; the overall success rate in brackets.
    ax.legend(loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=5 if len(methods) <= 5 else 4, frameon=False,
              columnspacing=1.0, handlelength=1.2)
    fig.tight_layout()  # an axes' legend is inside its layout box
    save(fig, f"per_category_{task}.png")


def push_bc_curve() -> None:
    """Behavior cloning's push success on the 50 spread test configs against demos, tested from
    random cameras and from the front; one line per head x camera trained on."""
    rows = json.loads((RESULTS / "push_bc_curve" / "curve.json").read_text())
    combos = {("paper", "front"): "tab:blue", ("paper", "random"): "tab:cyan",
              ("phased", "front"): "tab:red", ("phased", "random"): "tab:orange"}
    fig, axes = plt.subplots(1, 2, figsize=SIZE, sharey=True)
    for ax, tested in zip(axes, ("random", "front")):
        for (head, view), color in combos.items():
            cell = [r for r in rows if r["head"] == head and r["trained_on"] == view]
            # The line: seed 0 of the growing demo directory (pools 964, 1936); the fifth
            # session drew from another, earlier directory, so its runs are marks only.
            line = sorted((r["demos"], r[tested]) for r in cell if r["pool"] != "fifth" and r["seed"] == 0)
            ax.plot(*zip(*line), "o-", color=color, lw=2, label=f"{head} head, {view}-trained")
            other = [(r["demos"], r[tested]) for r in cell if r["pool"] != "fifth" and r["seed"] != 0]
            if other:
                ax.plot(*zip(*other), "o", mfc="none", color=color, ms=8)
            fifth = [(r["demos"], r[tested]) for r in cell if r["pool"] == "fifth"]
            if fifth:
                ax.plot(*zip(*fifth), "x", color=color, ms=9, mew=2)
        ax.set_xscale("log")
        ticks = sorted({r["demos"] for r in rows})
        ax.set_xticks(ticks, [str(t) for t in ticks], rotation=60, fontsize=10)
        ax.minorticks_off()
        ax.set_ylim(0, 0.8)
        ax.set_xlabel("demos (log scale)")
        ax.set_title(f"tested from {'random cameras' if tested == 'random' else 'the front'}")
    axes[0].set_ylabel("success on 50 test configs")
    # Marker keys for the legend (colourless entries).
    axes[1].plot([], [], "o", mfc="none", color="k", ms=8, label="other seeds")
    axes[1].plot([], [], "x", color="k", ms=9, mew=2, label="fifth session (own demo set)")
    handles = axes[0].get_legend_handles_labels()[0] + axes[1].get_legend_handles_labels()[0][-2:]
    legend = fig.legend(handles=handles, loc="lower center", ncol=3, frameon=False, columnspacing=1.0)
    fig.suptitle("Push behavior cloning: learning curve (lines: seed 0)")
    # tight_layout ignores a figure legend: lay the panels out above its measured height.
    fig.canvas.draw()
    fig.tight_layout(rect=(0, legend.get_window_extent().height / fig.bbox.height, 1, 1))
    save(fig, "push_bc_curve.png")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--reliability", type=Path, help="only the reliability figure of this results.json")
    args = parser.parse_args()
    if args.reliability:
        grasp_reliability(args.reliability, f"reliability_{args.reliability.parent.name}.png")
    else:
        grasp_learning_curve()
        grasp_reliability()
        per_category("grasp", RESULTS / "eval_grasp_test_w5_sel" / "results.json",
                     only=("selector_3d", "cons", "dexnet", "oracle", "best_fixed"))
        per_category("push", RESULTS / "eval_push_test_w5" / "results.json",
                     only=("selector_3d", "seed1", "oracle", "best_fixed", "abstract_3d", "abstract_3d_image"))
        per_category("transport", RESULTS / "eval_transport_test" / "results.json")
        push_bc_curve()
