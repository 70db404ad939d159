import json

from vglb.commands.common import refuse_given
from vglb.errors import check_int

NAME, HELP = "bench", "benchmarks (timings as ratios within one run)"


def add_arguments(p) -> None:
    p.add_argument("what", choices=("sim", "collect", "selector", "timestep", "transport"),
                   help="what to time; timestep: not a timing, how many outcomes change at half the physics step")
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")
    p.add_argument("--steps", type=int, default=3000, help="sim: control steps to time")


def run(args) -> None:
    from vglb.evaluation import bench

    if args.what != "sim":
        refuse_given(args, ("--steps",), "is for bench sim")
    check_int("--steps", args.steps, 150, 10**7)
    result = {"sim": lambda: bench.bench_sim(control_steps=args.steps), "collect": bench.bench_collect,
              "selector": bench.bench_selector, "timestep": bench.bench_timestep,
              "transport": bench.bench_transport}[args.what]()
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        for k, v in result.items():
            print(f"{k:26s} {v:.4g}" if isinstance(v, float) else f"{k:26s} {v}")
