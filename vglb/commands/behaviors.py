import json

from vglb.commands.common import add_task

NAME, HELP = "behaviors", "list a task's behavior library with its parameters"


def add_arguments(p) -> None:
    add_task(p)
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")


def run(args) -> None:
    from vglb.behaviors.base import behavior_names, make_behavior

    rows = [{"name": n, "params": make_behavior(args.task, n).params()} for n in behavior_names(args.task)]
    if args.json:
        print(json.dumps({"task": args.task, "behaviors": rows}, indent=1))
        return
    print(f"{len(rows)} {args.task} behaviors")
    for r in rows:
        print(f"  {r['name']:34s} {json.dumps(r['params'])}")
