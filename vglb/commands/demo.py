from pathlib import Path

from vglb.paths import claim_output_dir, owned_ancestor
from vglb.errors import VglbError, check_int
from vglb.tasks import task_names

NAME, HELP = "demo", "the main job on embedded defaults"


def add_arguments(p) -> None:
    p.add_argument("--task", choices=("all", *task_names()), default="all",
                   help="the task to show (default every task with a shipped selector: OUT/<task>/)")
    p.add_argument("--out", default="out/demo", help="output directory: OUT/<task>/ for each task")
    p.add_argument("--seed", type=int, default=0, help="seed that draws the unseen test objects")
    p.add_argument("--objects", type=int, default=6, help="unseen test objects to run")
    p.add_argument("--selector", help="a selector checkpoint (default: the task's shipped one; needs one --task)")


def _check_root(root: Path, tasks: list, seed: int) -> None:
    """OUT holds one demo per task (OUT/<task>/): it must be new, empty, a demo's, or hold only
    the task demos of a vglb from before the ownership mark (then it is marked now)."""
    from vglb.paths import OWNER, check_output_dir, dir_owner

    entries = [p for p in root.iterdir() if not p.name.startswith(".")] if root.is_dir() else []
    legacy = (dir_owner(root) is None and entries and owned_ancestor(root) is None
              and all(p.name in task_names() and dir_owner(p) == "demo" for p in entries))
    if not legacy:
        check_output_dir(root, "demo")
    for task in tasks:
        check_output_dir(root / task, "demo", nested_ok=True)
        check_output_dir(root / task / f"evaluation_seed{seed}", "evaluation", nested_ok=True)  # it is replaced
    if legacy:
        (root / OWNER).write_text('{"kind": "demo"}\n')


def run(args) -> None:
    from vglb.behaviors.base import behavior_names
    from vglb.objects.catalogue import catalogue
    from vglb.evaluation.demo import run_demo
    from vglb.selector.checkpoint import PRETRAINED_DIR, load_checkpoint, pretrained_selector

    if not args.out.strip():  # Path("") would be the current directory
        raise VglbError("--out must name a directory")
    root = Path(args.out)
    check_int("--seed", args.seed, 0, 2**32 - 1)
    shipped = [t for t in task_names() if (PRETRAINED_DIR / f"selector_{t}.pt").is_file()]
    tasks = shipped if args.task == "all" else [args.task]
    if args.selector is not None and len(tasks) > 1:
        raise VglbError("--selector is one task's checkpoint: give --task too")
    for task in tasks:  # every input before anything is made
        n = len(catalogue(task, "test"))
        if not 1 <= args.objects <= n:
            raise VglbError(f"--objects must be 1..{n} (the {task} test split), got {args.objects}")
        if args.selector is not None and not args.selector.strip():
            raise VglbError("--selector must name a checkpoint file")
        load_checkpoint(args.selector if args.selector is not None else pretrained_selector(task), task=task, behaviors=behavior_names(task))
    _check_root(root, tasks, args.seed)
    claim_output_dir(root, "demo")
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
