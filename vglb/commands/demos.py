from vglb.baselines.bc import DemosJob, collect_demos
from vglb.commands.common import add_runner, output_dir, runner
from vglb.objects.catalogue import SPLITS

NAME, HELP = "demos", "successful push-library demonstrations with camera frames (for BC)"


def add_arguments(p) -> None:
    p.add_argument("--task", choices=("push",), required=True)
    p.add_argument("--split", choices=SPLITS, default=DemosJob.split)
    p.add_argument("--out", required=True, help="directory, one file per config (run again to resume)")
    p.add_argument("--tries", type=int, default=DemosJob.tries, help="rollouts of each expert before giving up on a config")
    p.add_argument("--limit", type=int, help="only the first N configs of the split")
    add_runner(p)


def run(args) -> None:
    job = DemosJob(out=str(output_dir(args.out)), split=args.split, limit=args.limit, tries=args.tries,
                   runner=runner(args))
    s = collect_demos(job)
    print(f"{args.out}: {s['demos']} demonstrations, {s['no_demo']} configs without a successful one "
          f"({s['seconds']:.0f} s)")
