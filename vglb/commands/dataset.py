import json
from pathlib import Path

from vglb.commands.common import add_runner, runner

NAME, HELP = "dataset", "inspect a label dataset, or render a label table's observations"


def add_arguments(p) -> None:
    sub = p.add_subparsers(dest="action", required=True, parser_class=type(p))
    i = sub.add_parser("info", help="schema, counts and the per-behavior success table")
    i.add_argument("dir", help="the dataset's directory (vglb collect --out)")
    i.add_argument("--json", action="store_true", help="print the whole summary as JSON")
    o = sub.add_parser("observe", help="render a label table's observations from its configs (no rollout)")
    o.add_argument("dir", help="a label table (e.g. labels/grasp/train): a dataset without observations.h5")
    add_runner(o)


def run(args) -> None:
    if args.action == "observe":
        _observe(args)
        return
    from vglb.labels.dataset import info

    summary = info(Path(args.dir))
    if args.json:
        print(json.dumps(summary, indent=1, sort_keys=True))
        return
    c = summary["counts"]
    print(f"{args.dir}: {summary['format']} v{summary['schema_version']}, {summary['task']}/{summary['split']}, "
          f"{'finalised' if summary['finalised'] else 'in progress'}")
    print(f"  {c['configs_done']}/{c['configs']} configs, {c['behaviors']} behaviors, {c['pairs_done']} pairs, "
          f"{c['rollouts']} rollouts, {summary['repeats']} repeats, state from {summary['state_source']}")
    if "observations" in summary and not summary["observations"]["rendered"]:
        print(f"  a label table: no observations.h5; 'vglb dataset observe {args.dir}' renders them (no rollout)")
    elif "observations" in summary:  # finalised: info read every observation
        print("  observations.h5: every config read and matching its sha256 checksum"
              if summary["observations"]["checksums"] == "sha256" else
              "  observations.h5: has no checksums (written by an earlier vglb): every config read, none unreadable")
    if "behaviors" not in summary:
        return
    cats = list(summary["categories"])
    print("\n  success rate per behavior and category (configs per category: "
          + ", ".join(f"{k} {v}" for k, v in summary["categories"].items()) + ")")
    print(f"  {'behavior':34s} {'all':>5s} {'best':>4s} " + " ".join(f"{c[:5]:>5s}" for c in cats))
    for name, b in summary["behaviors"].items():
        print(f"  {name:34s} {b['success_rate']:5.2f} {b['best_for']:4d} "
              + " ".join(f"{b['per_category'][c]:5.2f}" for c in cats))
    o, f = summary["oracle"], summary["best_fixed"]
    print(f"  {'oracle (best per config)':34s} {o['success_rate']:5.2f}      "
          + " ".join(f"{o['per_category'][c]:5.2f}" for c in cats))
    print(f"  {'best fixed: ' + f['behavior']:34s} {f['success_rate']:5.2f}      "
          + " ".join(f"{f['per_category'][c]:5.2f}" for c in cats))
    if "oracle_clean" in summary:  # schema 2: the hand's physics
        o = summary["oracle_clean"]
        print(f"  {'oracle, clean successes only':34s} {o['success_rate']:5.2f}      "
              + " ".join(f"{o['per_category'][c]:5.2f}" for c in cats))
        print(f"\n  artefact successes (beyond the Franka Hand's limits: held wider than 80.5 mm or a finger deeper "
              f"than 1.5 mm): {summary['artefact_successes']} of {summary['successes']}; successes with a finger "
              f"deeper than 1.5 mm in the object: {summary['successes_deeper_than_1_5mm']}; configs no clean success "
              f"solves: {o['unsolved_configs']}")
        for c, u in summary.get("unsolved", {}).items():
            reasons = ", ".join(f"{k} {v}" for k, v in u["reasons"].items())
            print(f"    {c}: {u['configs']} unsolved; their rollouts: {reasons}")


def _observe(args) -> None:
    import time

    from vglb.labels.collect import observe
    from vglb.labels.dataset import OBSERVATIONS
    from vglb.paths import check_output_dir

    check_output_dir(args.dir, "label dataset", flag="dir")
    t0 = time.perf_counter()
    summary, rendered = observe(Path(args.dir), runner(args))
    c = summary["counts"]
    if rendered:
        print(f"{args.dir}: observations of {c['configs']} configs rendered in {time.perf_counter() - t0:.0f} s "
              f"({OBSERVATIONS}; its {c['pairs_done']} labels unchanged)")
    else:
        print(f"{args.dir}: has its observations already ({OBSERVATIONS}, every checksum verified)")
