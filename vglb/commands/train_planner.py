from vglb.commands.common import add_runner, refuse_given, runner
from vglb.errors import VglbError
from vglb.paths import check_output_checkpoint, check_output_dir
from vglb.settings import PLANNER_KINDS, PlannerSettings

NAME, HELP = "train-planner", "train a grasp-planner baseline (dexnet: a GQ-CNN; graspnet_6dof) on the training splits"
D = PlannerSettings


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
    p.add_argument("--kind", choices=PLANNER_KINDS, required=True, help="the planner to train")
    p.add_argument("--out", required=True, help="checkpoint file to write")
    p.add_argument("--data", required=True, help="directory for its labelled grasps (run again to resume)")
    p.add_argument("--splits", default=",".join(f"{s}:{n}" for s, n in D.splits),
                   help="training configs, SPLIT:N comma-separated (the first N of each)")
    p.add_argument("--epochs", type=int, default=D.epochs, help="dexnet: epochs on the analytic labels")
    p.add_argument("--finetune-epochs", type=int, default=D.finetune_epochs,
                   help="dexnet: epochs on executed grasps (0: no fine-tuning, no rollouts)")
    p.add_argument("--finetune-configs", type=int, default=D.finetune_configs,
                   help="dexnet: run its grasps on this many training configs, spread evenly")
    p.add_argument("--max-examples", type=int, default=D.max_examples, help="dexnet: analytic examples per epoch")
    p.add_argument("--steps", type=int, default=D.steps, help="graspnet_6dof: training steps of its sampler and evaluator")
    p.add_argument("--seed", type=int, default=D.seed, help="seed of the weights, the grasps drawn and the views")
    add_runner(p)


DEXNET_FLAGS = ("--epochs", "--finetune-epochs", "--finetune-configs", "--max-examples")
GRASPNET_FLAGS = ("--steps",)


def run(args) -> None:
    from vglb.baselines.gqcnn import PLANNER_FORMAT
    from vglb.baselines.planner_train import PlannerJob, train_planner

    refuse_given(args, GRASPNET_FLAGS if args.kind == "dexnet" else DEXNET_FLAGS, f"is not used by --kind {args.kind}")
    if args.finetune_epochs == 0:
        refuse_given(args, ("--finetune-configs",), "is for fine-tuning on executed grasps; --finetune-epochs 0 does none")

    out = check_output_checkpoint(args.out, PLANNER_FORMAT, "grasp planner")
    check_output_dir(args.data, "planner data", flag="--data")
    job = PlannerJob(out=str(out), data=args.data, kind=args.kind, splits=_splits(args.splits), epochs=args.epochs,
                     steps=args.steps, finetune_configs=args.finetune_configs, finetune_epochs=args.finetune_epochs, max_examples=args.max_examples,
                     executed=args.finetune_epochs > 0, seed=args.seed, runner=runner(args))
    info = train_planner(job)
    n = info.get("analytic_examples", info.get("poses"))
    print(f"wrote {args.out} ({args.kind}: {n} analytic grasps, {info['wall_seconds']:.0f} s)")
