from pathlib import Path

import numpy as np

from vglb.commands.common import add_task, output_file, refuse_given
from vglb.commands.objects import check_category
from vglb.errors import VglbError, check_float, check_int
from vglb.settings import SPLITS

NAME, HELP = "render", "write a picture of all views (rgb, depth, mask) of one config"


def add_arguments(p) -> None:
    add_task(p, default="grasp")
    p.add_argument("--split", choices=SPLITS, default="test", help="the catalogue's split")
    p.add_argument("--index", type=int, default=0, help="config index (within --category if given)")
    p.add_argument("--category", help="render the --index'th config of this category")
    p.add_argument("--mesh", help="a user mesh file (OBJ, STL, GLB, ...) to render instead of a config")
    p.add_argument("--scale", type=float, default=1.0, help="scale of --mesh")
    p.add_argument("--mass", type=float, help="mass of --mesh in kg (default: from volume)")
    p.add_argument("--views", choices=("paper", "original", "random"), default="paper",
                   help="the paper's 5 cameras, the original code's, or 5 drawn at random")
    p.add_argument("--seed", type=int, default=0, help="seed of --views random")
    p.add_argument("--pixels", type=int, default=128, help="each view's width and height in pixels")
    p.add_argument("--out", required=True, help="the picture to write (.png or .jpg)")


def _views(kind: str, seed: int):
    from vglb.perception.views import original_views, paper_views, sample_views

    if kind == "paper":
        return paper_views()
    if kind == "original":
        return original_views()
    return sample_views(np.random.default_rng(seed), 5)


def run(args) -> None:
    from vglb.evaluation.media import views_sheet, write_image
    from vglb.objects.catalogue import Config, catalogue, get_config
    from vglb.objects.mesh_import import import_mesh
    from vglb.tasks import make_env

    if args.mesh is None:
        refuse_given(args, ("--scale", "--mass"), "is for --mesh")
    else:
        refuse_given(args, ("--index", "--category"), "picks a catalogue config; not with --mesh")
    if args.views != "random":
        refuse_given(args, ("--seed",), "is for --views random")
    out = output_file(args.out, (".png", ".jpg", ".jpeg"))
    check_int("--seed", args.seed, 0, 2**32 - 1)
    check_int("--pixels", args.pixels, 16, 1024)
    if args.mesh is not None:
        check_float("--scale", args.scale, 0.0, lo_open=True)
        if args.mass is not None:
            check_float("--mass", args.mass, 0.0, lo_open=True)
        import_mesh(args.mesh, scale=args.scale, mass=args.mass)  # validates before building a scene
        cfg = Config(task=args.task, split=args.split, category="custom", shape_seed=0, mesh_index=0, copy=0,
                     mesh={"path": str(Path(args.mesh).resolve()), "scale": args.scale, "mass": args.mass})
    elif args.category is not None:
        check_category(args.category)
        configs = [c for c in catalogue(args.task, args.split) if c.category == args.category]
        if not configs:
            raise VglbError(f"{args.task}/{args.split} has no {args.category} configs")
        if not 0 <= args.index < len(configs):
            raise VglbError(f"index {args.index} out of range: {args.task}/{args.split} has "
                            f"{len(configs)} {args.category} configs (0..{len(configs) - 1})")
        cfg = configs[args.index]
    else:
        cfg = get_config(args.task, args.split, args.index)
    env = make_env(args.task, split=args.split, render_views=False)
    env.reset(seed=0, options={"config": cfg})
    views = _views(args.views, args.seed)
    sheet = views_sheet(env.observe_views(views, size=args.pixels))
    write_image(out, sheet)
    print(f"wrote {out} ({cfg.category}, config {cfg.id}, {len(views)} views of rgb/depth/mask)")
    env.close()
