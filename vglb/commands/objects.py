import json

from vglb.commands.common import add_split, add_task
from vglb.errors import VglbError

NAME, HELP = "objects", "list the configuration catalogue with counts per category"


def add_arguments(p) -> None:
    add_task(p)
    add_split(p)
    p.add_argument("--category", help="only this category's configs")
    p.add_argument("--json", action="store_true", help="print JSON (every config) instead of the counts")


def check_category(category: str) -> None:
    from vglb.objects.generators import CATEGORIES

    if category not in CATEGORIES:
        raise VglbError(f"unknown category {category!r}; choose one of: {', '.join(CATEGORIES)}")


def run(args) -> None:
    from vglb.objects.catalogue import catalogue

    configs = catalogue(args.task, args.split)
    if args.category is not None:
        check_category(args.category)
        configs = [c for c in configs if c.category == args.category]
    counts: dict[str, int] = {}
    meshes: dict[str, set] = {}
    for c in configs:
        counts[c.category] = counts.get(c.category, 0) + 1
        meshes.setdefault(c.category, set()).add(c.shape_seed)
    if args.json:
        print(json.dumps({"task": args.task, "split": args.split, "total": len(configs),
                          "meshes": sum(len(v) for v in meshes.values()), "counts": counts,
                          "configs": [{"index": i, **{k: v for k, v in c.to_dict().items() if k != "views"}}
                                      for i, c in enumerate(configs)]}, indent=1))
        return
    print(f"{args.task}/{args.split}: {len(configs)} configs from {sum(len(v) for v in meshes.values())} meshes")
    print(f"{'category':10s} {'meshes':>6s} {'configs':>7s}")
    for cat, n in counts.items():
        print(f"{cat:10s} {len(meshes[cat]):6d} {n:7d}")
