import json

from vglb.errors import check_int
from vglb.evaluation import bench

NAME, HELP = "bench", "benchmarks (timings as ratios within one run)"


def add_arguments(p) -> None:
    p.add_argument("what", choices=("sim", "collect", "selector", "timestep", "transport"),
                   help="timestep: not a timing; how many outcomes change at half the physics step")
    p.add_argument("--json", action="store_true")
    p.add_argument("--steps", type=int, default=3000, help="sim: control steps to time")


def run(args) -> None:
    check_int("--steps", args.steps, 150, 10**7)
    result = {"sim": lambda: bench.bench_sim(control_steps=args.steps), "collect": bench.bench_collect,
              "selector": bench.bench_selector, "timestep": bench.bench_timestep,
              "transport": bench.bench_transport}[args.what]()
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        for k, v in result.items():
            print(f"{k:26s} {v:.4g}" if isinstance(v, float) else f"{k:26s} {v}")
