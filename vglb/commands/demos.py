from vglb.commands.common import add_runner, runner
from vglb.settings import SPLITS
from vglb.settings import DemosSettings as D
from vglb.paths import check_output_dir

NAME, HELP = "demos", "successful push-library demonstrations with camera frames (for BC)"


def add_arguments(p) -> None:
    p.add_argument("--task", choices=("push",), required=True, help="the task (demonstrations are push's)")
    p.add_argument("--split", choices=SPLITS, default=D.split, help="the catalogue's split")
    p.add_argument("--out", required=True, help="directory, one file per config (run again to resume)")
    p.add_argument("--tries", type=int, default=D.tries, help="rollouts of each expert before giving up on a config")
    p.add_argument("--repeats", type=int, default=D.repeats,
                   help="demonstrations per config, each from seeds of its own (the paper: 15); more, run again, adds to them")
    p.add_argument("--memoryless", action="store_true",
                   help="the experts act with their phase read off the state: every label a function of what a policy sees")
    p.add_argument("--noise", type=float, default=D.noise,
                   help="m: perturb the executed targets by this per axis, the labels not (they show the way back)")
    p.add_argument("--limit", type=int, help="only the first N configs of the split")
    add_runner(p)


def run(args) -> None:
    from vglb.baselines.bc import DemosJob, collect_demos

    job = DemosJob(out=str(check_output_dir(args.out, "demonstrations")), split=args.split, limit=args.limit, tries=args.tries,
                   repeats=args.repeats, memoryless=args.memoryless, noise=args.noise,
                   runner=runner(args))
    s = collect_demos(job)
    print(f"{args.out}: {s['demos']} demonstrations, {s['no_demo']} without a successful one "
          f"({s['seconds']:.0f} s)")
