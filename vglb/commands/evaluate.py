import dataclasses
import sys
from pathlib import Path

from vglb.commands.common import add_meshes, add_runner, mesh_configs_of, name_value, refuse_given, runner
from vglb.errors import VglbError
from vglb.settings import SPLITS, STATE_SOURCES, EvaluateSettings
from vglb.paths import check_output_dir
from vglb.tasks import task_names

NAME, HELP = "evaluate", "select and execute behaviors on a split, beside the baselines"
D = EvaluateSettings


def add_arguments(p) -> None:
    p.add_argument("--task", choices=task_names(), help="the task; required unless --check-against")
    p.add_argument("--split", choices=SPLITS, default=D.split, help="the catalogue's split")
    p.add_argument("--selector", help="the 3D selector's checkpoint (vglb train); required unless --policies-only")
    p.add_argument("--selector-2d", help="the 2D baseline's checkpoint (vglb train --encoder 2d)")
    p.add_argument("--selector-top", help="the top-grasps-only checkpoint (vglb train --behaviors top)")
    p.add_argument("--extra", action="append", metavar="NAME=CKPT", help="more selectors to run beside")
    p.add_argument("--policy", action="append", metavar="NAME=CKPT",
                   help="push: a single-policy baseline (vglb train-policy), e.g. abstract_3d_image=bc.pt; "
                        "grasp: a grasp planner (vglb train-planner), e.g. dexnet=out/planners/dexnet.pt")
    p.add_argument("--policies-only", action="store_true",
                   help="run the --policy checkpoints alone, without the selectors, the library and the baselines "
                        "(e.g. a learning curve's points)")
    p.add_argument("--labels", help="the split's label dataset: the oracle row and the offline metric")
    p.add_argument("--train-labels", help="the train split's labels: the best fixed behavior is chosen on them "
                                          "(default: as the --selector checkpoint recorded it)")
    p.add_argument("--out", required=True, help="output directory (run again to resume)")
    p.add_argument("--protocols", default=",".join(D.protocols), help="view protocols, comma-separated")
    p.add_argument("--views", type=int, default=D.n_views, help="cameras per config (random and unseen protocols)")
    p.add_argument("--limit", type=int, help="only the first N configs of the split (with --check-against: of that run)")
    p.add_argument("--spread", type=int, metavar="N",
                   help="N configs evenly spaced through the split (every category; e.g. a train-split check; "
                        "with --check-against: through that run)")
    p.add_argument("--source", choices=STATE_SOURCES,
                   help="where the behaviors get the object state from (default: the task's: multiview for grasp, "
                        "ground_truth for push: push behaviors are closed loop)")
    add_runner(p)
    add_meshes(p)
    p.add_argument("--objects", help="a name for the --meshes objects in results.json (default: their --meshes)")
    p.add_argument("--abstain-below", type=float, metavar="P",
                   help="also report acting only where a selector's calibrated probability of success is >= P")
    p.add_argument("--tries", type=int, default=D.tries,
                   help="after a failure the 3D selector tries again from where the object lies, up to N tries")
    p.add_argument("--videos", type=int, default=D.videos,
                   help="videos of this many successes and failures (default: 2; 0 with --check-against)")
    p.add_argument("--check-against", metavar="DIR",
                   help="an evaluation's output (e.g. results/eval_grasp_test_grown41): run its first --limit "
                        "configs (or --spread N of them) again with its settings (its evaluation.json) and seeds "
                        "into --out, and print per config, protocol and method whether the outcome is identical to "
                        "its records; exit 1 if any differs. --selector, --extra, --policy, --labels: its "
                        "checkpoints or labels where they are not found")


POLICIES_ONLY_IGNORES = ("--selector", "--selector-2d", "--selector-top", "--extra", "--labels", "--train-labels",
                         "--abstain-below")


# Recorded in the checked evaluation's evaluation.json (or no part of a check).
CHECK_IGNORES = ("--task", "--split", "--policies-only", "--train-labels", "--protocols", "--views", "--source",
                 "--meshes", "--objects", "--abstain-below", "--tries")


def run(args) -> None:
    from vglb.evaluation.evaluate import BASELINES, EvaluateJob, check_checkpoints, evaluate
    from vglb.evaluation.protocols import spread_indices

    if args.check_against is not None:
        return check_against(args)
    if args.task is None:
        raise VglbError("--task is required (unless --check-against)")
    if args.policies_only:  # --tries 1 and --videos 0 (what it does) are accepted: recorded runs give them
        ignored = POLICIES_ONLY_IGNORES + (("--tries",) if args.tries > 1 else ()) + (("--videos",) if args.videos else ())
        refuse_given(args, ignored, "is not used with --policies-only (the --policy checkpoints run alone)")
    if not {"random", "unseen"} & set(args.protocols.split(",")):
        refuse_given(args, ("--views",), "counts the cameras of the random and unseen protocols; --protocols has neither")
    selectors = {"selector_3d": args.selector} if args.selector else {}
    for name, path in (("selector_2d", args.selector_2d), ("top_grasps_only", args.selector_top)):
        if path:
            selectors[name] = path
    for extra in args.extra or []:
        name, path = name_value(extra, "--extra")
        if name in selectors or name in BASELINES:
            raise VglbError(f"--extra name {name!r} is taken")
        selectors[name] = path
    policies = {}
    for spec in args.policy or []:
        name, path = name_value(spec, "--policy")
        if name in selectors or name in BASELINES or name in policies:
            raise VglbError(f"--policy name {name!r} is taken")
        policies[name] = path
    if args.meshes is not None and args.spread is not None:
        raise VglbError("--spread spaces configs through the catalogue's split; with --meshes use --limit")
    if args.objects is not None and args.meshes is None:
        raise VglbError("--objects names --meshes objects")
    job = EvaluateJob(out=str(check_output_dir(args.out, "evaluation")), selectors=selectors, task=args.task, split=args.split,
                      labels=args.labels, train_labels=args.train_labels, policies=policies,
                      protocols=tuple(args.protocols.split(",")), n_views=args.views, limit=args.limit,
                      indices=None if args.spread is None else spread_indices(args.task, args.split, args.spread),
                      source=args.source, videos=args.videos, runner=runner(args),
                      command="vglb " + " ".join(sys.argv[1:]), abstain_below=args.abstain_below, tries=args.tries,
                      policies_only=args.policies_only)  # every check before the meshes' minutes of decomposition
    check_checkpoints(job)
    configs = mesh_configs_of(args, args.task, args.split)
    if configs is not None:
        job = dataclasses.replace(job, configs=configs, objects=args.objects or args.meshes)
    results = evaluate(job)
    print(f"wrote {Path(args.out) / 'results.json'} and {Path(args.out) / 'report.md'}")
    for p, block in results["protocols"].items():
        print(f"views {p}: " + "  ".join(f"{n} {m['success_rate']:.3f}" for n, m in block["methods"].items()))


def check_against(args) -> None:
    """--check-against DIR: DIR's first --limit (or --spread) configs evaluated again, the outcomes compared."""
    import json
    import time

    from vglb.evaluation.evaluate import BASELINES, evaluate
    from vglb.evaluation.reevaluate import check_job, compare, read_run, report

    refuse_given(args, CHECK_IGNORES, f"comes from {Path(args.check_against) / 'evaluation.json'} with "
                                      "--check-against: leave it out")
    checkpoints = {name: (getattr(args, name_attr), flag) for name, name_attr, flag in
                   (("selector_3d", "selector", "--selector"), ("selector_2d", "selector_2d", "--selector-2d"),
                    ("top_grasps_only", "selector_top", "--selector-top")) if getattr(args, name_attr)}
    for flag, specs in (("--extra", args.extra), ("--policy", args.policy)):
        for spec in specs or []:
            name, path = name_value(spec, flag)
            if name in checkpoints or name in BASELINES:
                raise VglbError(f"{flag} name {name!r} is taken")
            checkpoints[name] = (path, f"{flag} {spec}")
    out = check_output_dir(args.out, "evaluation")
    job, old, skipped, n_run = check_job(args.check_against, out, limit=args.limit, spread=args.spread,
                                         checkpoints=checkpoints, labels=args.labels, runner=runner(args),
                                         videos=args.videos if "--videos" in args.given_flags else 0,
                                         command="vglb " + " ".join(sys.argv[1:]))
    t0 = time.perf_counter()
    evaluate(job)
    seconds = time.perf_counter() - t0
    rows = compare(old, read_run(out)[1], skipped)
    lines, same = report(rows, args.check_against, n_run, skipped)
    lines.append(f"evaluated again in {seconds:.0f} s into {out}; the comparison: {out / 'check.json'}")
    (out / "check.json").write_text(json.dumps({"against": str(args.check_against), "identical": same,
                                                "not_run_again": skipped, "seconds": round(seconds, 1),
                                                "rows": rows}, indent=1))
    print("\n".join(lines))
    if not same:
        raise SystemExit(1)
