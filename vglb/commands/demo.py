from pathlib import Path

from vglb.commands.common import output_dir
from vglb.errors import VglbError, check_int
from vglb.evaluation.demo import run_demo
from vglb.selector.checkpoint import PRETRAINED_DIR
from vglb.tasks import task_names

NAME, HELP = "demo", "the main job on embedded defaults"


def add_arguments(p) -> None:
    p.add_argument("--task", choices=("all", *task_names()), default="all",
                   help="the task to show (default every task with a shipped selector: OUT/<task>/)")
    p.add_argument("--out", default="out/demo")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--objects", type=int, default=6, help="unseen test objects to run")
    p.add_argument("--selector", help="a selector checkpoint (default: the task's shipped one; needs one --task)")


def run(args) -> None:
    root = output_dir(args.out)
    check_int("--seed", args.seed, 0, 2**32 - 1)
    shipped = [t for t in task_names() if (PRETRAINED_DIR / f"selector_{t}.pt").is_file()]
    tasks = shipped if args.task == "all" else [args.task]
    if args.selector and len(tasks) > 1:
        raise VglbError("--selector is one task's checkpoint: give --task too")
    for task in tasks:
        out = Path(root) / task
        result = run_demo(out, seed=args.seed, n_objects=args.objects, selector=args.selector, task=task)
        print(f"{task}: wrote {out / result['report']} ({len(result['configs'])} unseen test objects, "
              "3 random cameras each)")
        for v in result["videos"]:
            print(f"wrote {out / v}")
        for pic in result["pictures"]:
            print(f"wrote {out / pic}")
        print(f"{task}: executed success: " + "  ".join(f"{n} {r:.2f}" for n, r in result["success"].items()))
