from pathlib import Path

from vglb.commands.common import output_dir
from vglb.errors import check_int
from vglb.evaluation.demo import run_demo

NAME, HELP = "demo", "the main job on embedded defaults"


def add_arguments(p) -> None:
    p.add_argument("--out", default="out/demo")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--objects", type=int, default=6, help="unseen test objects to run")
    p.add_argument("--selector", help="a selector checkpoint (default: the shipped one)")


def run(args) -> None:
    out = output_dir(args.out)
    check_int("--seed", args.seed, 0, 2**32 - 1)
    result = run_demo(Path(out), seed=args.seed, n_objects=args.objects, selector=args.selector)
    print(f"wrote {out / result['report']} ({len(result['configs'])} unseen test objects, 3 random cameras each)")
    for v in result["videos"]:
        print(f"wrote {out / v}")
    for pic in result["pictures"]:
        print(f"wrote {out / pic}")
    print("executed success: " + "  ".join(f"{n} {r:.2f}" for n, r in result["success"].items()))
