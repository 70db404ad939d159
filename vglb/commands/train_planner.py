from vglb.baselines.planner_train import KINDS, PlannerJob, train_planner
from vglb.commands.common import add_runner, output_dir, output_file, runner
from vglb.errors import VglbError

NAME, HELP = "train-planner", "train a grasp-planner baseline (dexnet: a GQ-CNN; graspnet_6dof) on the training splits"
D = PlannerJob


def _splits(text: str) -> tuple:
    out = []
    for part in (p for p in text.split(",") if p):
        split, _, n = part.partition(":")
        try:
            out.append((split, int(n)))
        except ValueError:
            raise VglbError(f"--splits takes SPLIT:N pairs, comma-separated (e.g. train-xl:520), got {part!r}") from None
    if not out:
        raise VglbError("--splits names no split")
    return tuple(out)


def add_arguments(p) -> None:
    p.add_argument("--kind", choices=KINDS, required=True)
    p.add_argument("--out", required=True, help="checkpoint file to write")
    p.add_argument("--data", required=True, help="directory for its labelled grasps (run again to resume)")
    p.add_argument("--splits", default=",".join(f"{s}:{n}" for s, n in D.splits),
                   help="training configs, SPLIT:N comma-separated (the first N of each)")
    p.add_argument("--epochs", type=int, default=D.epochs, help="on the analytic labels")
    p.add_argument("--finetune-epochs", type=int, default=D.finetune_epochs,
                   help="on executed grasps (0: no fine-tuning, no rollouts)")
    p.add_argument("--finetune-configs", type=int, default=D.finetune_configs,
                   help="dexnet: run its grasps on this many training configs, spread evenly")
    p.add_argument("--max-examples", type=int, default=D.max_examples, help="dexnet: analytic examples per epoch")
    p.add_argument("--steps", type=int, default=D.steps, help="graspnet_6dof: training steps of its sampler and evaluator")
    p.add_argument("--seed", type=int, default=D.seed)
    add_runner(p)


def run(args) -> None:
    out = output_file(args.out)
    output_dir(args.data)
    job = PlannerJob(out=str(out), data=args.data, kind=args.kind, splits=_splits(args.splits), epochs=args.epochs,
                     steps=args.steps, finetune_configs=args.finetune_configs, finetune_epochs=args.finetune_epochs, max_examples=args.max_examples,
                     executed=args.finetune_epochs > 0, seed=args.seed, runner=runner(args))
    info = train_planner(job)
    n = info.get("analytic_examples", info.get("poses"))
    print(f"wrote {args.out} ({args.kind}: {n} analytic grasps, {info['wall_seconds']:.0f} s)")
