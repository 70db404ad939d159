"""The `vglb` command. User mistakes get one line on stderr and exit code 2."""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from vglb.errors import VglbError


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one clear line instead of usage + error
        print(f"vglb: error: {message} (see 'vglb --help')", file=sys.stderr)
        sys.exit(2)


def _views(kind: str, seed: int):
    import numpy as np

    from vglb.sim.camera import original_views, paper_views, sample_views

    if kind == "paper":
        return paper_views()
    if kind == "original":
        return original_views()
    return sample_views(np.random.default_rng(seed), 5)


def cmd_objects(args) -> None:
    from vglb.objects.catalogue import catalogue

    configs = catalogue(args.task, args.split)
    if args.category:
        _check_category(args.category)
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


def _check_category(category: str) -> None:
    from vglb.objects.generators import CATEGORIES

    if category not in CATEGORIES:
        raise VglbError(f"unknown category {category!r}; choose one of: {', '.join(CATEGORIES)}")


def cmd_render(args) -> None:
    from vglb.evaluation.media import views_sheet, write_image
    from vglb.objects.catalogue import Config, catalogue, get_config
    from vglb.tasks.tabletop import GraspEnv, PushEnv

    if args.mesh:
        from vglb.objects.mesh_import import import_mesh

        import_mesh(args.mesh, scale=args.scale, mass=args.mass)  # validates before building a scene
        cfg = Config(task=args.task, split=args.split, category="custom", shape_seed=0, mesh_index=0, copy=0,
                     mesh={"path": str(Path(args.mesh).resolve()), "scale": args.scale, "mass": args.mass})
    elif args.category:
        _check_category(args.category)
        configs = [c for c in catalogue(args.task, args.split) if c.category == args.category]
        if not 0 <= args.index < len(configs):
            raise VglbError(f"index {args.index} out of range: {args.task}/{args.split} has "
                            f"{len(configs)} {args.category} configs (0..{len(configs) - 1})")
        cfg = configs[args.index]
    else:
        cfg = get_config(args.task, args.split, args.index)
    env = (GraspEnv if args.task == "grasp" else PushEnv)(split=args.split, render_views=False)
    env.reset(seed=0, options={"config": cfg})
    views = _views(args.views, args.seed)
    sheet = views_sheet(env.observe_views(views, size=args.size))
    out = Path(args.out)
    if out.suffix.lower() not in (".png", ".jpg", ".jpeg"):
        raise VglbError(f"--out must end in .png or .jpg, got {out.name!r}")
    write_image(out, sheet)
    print(f"wrote {out} ({cfg.category}, config {cfg.id}, {len(views)} views of rgb/depth/mask)")
    env.close()


def cmd_demo(args) -> None:
    from vglb.evaluation.demo import run_demo

    result = run_demo(Path(args.out), seed=args.seed, n_objects=args.objects, selector=args.selector)
    out = Path(args.out)
    print(f"wrote {out / result['report']} ({len(result['configs'])} unseen test objects, 3 random cameras each)")
    for v in result["videos"]:
        print(f"wrote {out / v}")
    for pic in result["pictures"]:
        print(f"wrote {out / pic}")
    print("executed success: " + "  ".join(f"{n} {r:.2f}" for n, r in result["success"].items()))


def cmd_behaviors(args) -> None:
    from vglb.behaviors.base import behavior_names, make_behavior

    rows = [{"name": n, "params": make_behavior(args.task, n).params()} for n in behavior_names(args.task)]
    if args.json:
        print(json.dumps({"task": args.task, "behaviors": rows}, indent=1))
        return
    print(f"{len(rows)} {args.task} behaviors")
    for r in rows:
        print(f"  {r['name']:34s} {json.dumps(r['params'])}")


def cmd_train_behavior(args) -> None:
    from vglb.behaviors.push_train import behavior_name, cem, save_behavior

    if args.learner == "rl":
        from vglb.baselines.rl import train_rl

        if args.out is None:
            raise VglbError("an RL behavior is not added to the library: give --out PATH (PATH.zip and PATH.json)")
        s = train_rl(args.subset, args.out, algo=args.algo, minutes=args.minutes, seed=args.seed)
        print(f"wrote {args.out}.zip: {s['algo']} on {args.subset}, success on {s['measured_on']} of the subset's "
              f"{s['subset_configs']} configs {s['success']:.3f}, {s['env_steps']} env steps, "
              f"{s['cpu_seconds']:.0f} CPU-s (stopped: {s['stopped']})")
        return
    if args.out is None:
        args.out = str(Path(__file__).resolve().parent / "models" / "push_library.json")
    entry = cem(args.subset, iterations=args.iterations, population=args.population, configs=args.configs,
                seed=args.seed, workers=args.workers)
    path = save_behavior(entry, args.out)
    s = entry["success"]
    print(f"wrote {behavior_name(args.subset)} to {path}: success on {entry['measured_on']} of the subset's "
          f"{entry['subset_configs']} configs {s['learned']:.3f} (untrained {s['untrained']:.3f}), "
          f"{entry['cpu_seconds']:.0f} s")


def cmd_demos(args) -> None:
    from vglb.baselines.imitation import collect_demos
    from vglb.objects.catalogue import catalogue

    configs = catalogue("push", args.split)[:args.limit]
    s = collect_demos(args.out, configs, tries=args.tries, workers=args.workers)
    print(f"{args.out}: {s['demos']} demonstrations, {s['no_demo']} configs without a successful one "
          f"({s['seconds']:.0f} s)")


def cmd_train_policy(args) -> None:
    from vglb.baselines import imitation

    if args.kind == "bc":
        if not args.demos:
            raise VglbError("--kind bc needs --demos DIR (vglb demos --task push --out DIR)")
        r = imitation.train_bc(args.demos, args.out, view=args.view, epochs=args.epochs, seed=args.seed,
                               max_demos=args.limit)
    else:
        from vglb.objects.catalogue import catalogue

        if not args.selector:
            raise VglbError("--kind dagger needs --selector CKPT (a push selector: vglb train --task push)")
        configs = catalogue("push", "train")[:args.limit]
        r = imitation.train_dagger(args.selector, args.out, configs, iterations=args.iterations,
                                   episodes=args.episodes, seed=args.seed)
    print(f"wrote {args.out} ({args.kind}, {r['cpu_seconds']:.0f} CPU-s)")


def cmd_collect(args) -> None:
    from vglb.labels.collect import collect

    summary = collect(args.task, args.split, args.out, repeats=args.repeats, backend=args.backend,
                      workers=args.workers, limit=args.limit, address=args.address, source=args.source,
                      extra_views=args.extra_views)
    c = summary["counts"]
    print(f"{args.out}: {c['configs_done']}/{c['configs']} configs, {c['pairs_done']} pairs, "
          f"{c['rollouts']} rollouts" + (", finalised" if summary["finalised"] else ""))
    if "oracle" in summary:
        print(f"oracle {summary['oracle']['success_rate']:.3f}   best fixed {summary['best_fixed']['behavior']} "
              f"{summary['best_fixed']['success_rate']:.3f}")


def cmd_dataset(args) -> None:
    from vglb.labels.dataset import info

    summary = info(Path(args.dir))
    if args.json:
        print(json.dumps(summary, indent=1, sort_keys=True))
        return
    c = summary["counts"]
    print(f"{args.dir}: {summary['format']} v{summary['schema_version']}, {summary['task']}/{summary['split']}, "
          f"{'finalised' if summary['finalised'] else 'in progress'}")
    print(f"  {c['configs_done']}/{c['configs']} configs, {c['behaviors']} behaviors, {c['pairs_done']} pairs, "
          f"{c['rollouts']} rollouts, {summary['repeats']} repeats, state from {summary['state_source']}")
    if "behaviors" not in summary:
        return
    cats = list(summary["categories"])
    print("\n  success rate per behavior and category (configs per category: "
          + ", ".join(f"{k} {v}" for k, v in summary["categories"].items()) + ")")
    print(f"  {'behavior':34s} {'all':>5s} {'best':>4s} " + " ".join(f"{c[:5]:>5s}" for c in cats))
    for name, b in summary["behaviors"].items():
        print(f"  {name:34s} {b['success_rate']:5.2f} {b['best_for']:4d} "
              + " ".join(f"{b['per_category'][c]:5.2f}" for c in cats))
    o, f = summary["oracle"], summary["best_fixed"]
    print(f"  {'oracle (best per config)':34s} {o['success_rate']:5.2f}      "
          + " ".join(f"{o['per_category'][c]:5.2f}" for c in cats))
    print(f"  {'best fixed: ' + f['behavior']:34s} {f['success_rate']:5.2f}      "
          + " ".join(f"{f['per_category'][c]:5.2f}" for c in cats))


def cmd_train(args) -> None:
    from vglb.behaviors.base import behavior_names, make_behavior
    from vglb.selector.model import preset
    from vglb.selector.train import offline_test, train

    names = behavior_names(args.task)
    if args.behaviors == "top":
        if args.task != "grasp":
            raise VglbError("--behaviors top is the grasp library's top grasps; pushing has no such subset")
        names = [n for n in names if make_behavior(args.task, n).params().get("top_grasp")]
    # "front": one camera, the paper's 0-degree view (index 2 of its 5): the single-view protocol
    view_pool, views = ([2], (1, 1)) if args.train_views == "front" else (None, (args.min_views, args.max_views))
    config = preset(args.config, len(names), args.task, encoder=args.encoder, aux_occupancy=args.aux_occupancy,
                    goal_frame=args.goal_frame)
    result = train(args.data, args.out, epochs=args.epochs, batch=args.batch, lr=args.lr, seed=args.seed,
                   soft_labels=args.soft_labels, config=config, behaviors=names, view_pool=view_pool, views=views,
                   turn_augment=args.turn_augment)
    print(f"wrote {args.out} ({result['train_configs']} training configs, {result['val_configs']} held out, "
          f"{len(names)} behaviors; best fixed on the training labels: {result['best_fixed']})")
    if args.test_data:
        report = offline_test(result["model"], names, args.test_data, seed=args.seed)
        print(json.dumps({"offline_test": report}))


def cmd_evaluate(args) -> None:
    from vglb.evaluation.evaluate import BASELINES, evaluate, spread_indices

    selectors = {"selector_3d": args.selector}
    for name, path in (("selector_2d", args.selector_2d), ("top_grasps_only", args.selector_top)):
        if path:
            selectors[name] = path
    for extra in args.extra or []:
        name, sep, path = extra.partition("=")
        if not sep or not name or not path:
            raise VglbError(f"--extra wants NAME=CHECKPOINT, got {extra!r}")
        if name in selectors or name in BASELINES:
            raise VglbError(f"--extra name {name!r} is taken")
        selectors[name] = path
    policies = {}
    for spec in args.policy or []:
        name, sep, path = spec.partition("=")
        if not sep or not name or not path:
            raise VglbError(f"--policy wants NAME=CHECKPOINT, got {spec!r}")
        if name in selectors or name in BASELINES or name in policies:
            raise VglbError(f"--policy name {name!r} is taken")
        policies[name] = path
    results = evaluate(args.out, selectors, task=args.task, split=args.split, labels=args.labels,
                       train_labels=args.train_labels, policies=policies,
                       protocols=[p for p in args.protocols.split(",") if p], n_views=args.views, limit=args.limit,
                       indices=None if args.spread is None else spread_indices(args.task, args.split, args.spread),
                       source=args.source, workers=args.workers, videos=args.videos,
                       command="vglb " + " ".join(sys.argv[1:]))
    print(f"wrote {Path(args.out) / 'results.json'} and {Path(args.out) / 'report.md'}")
    for p, block in results["protocols"].items():
        print(f"views {p}: " + "  ".join(f"{n} {m['success_rate']:.3f}" for n, m in block["methods"].items()))


def cmd_bench(args) -> None:
    from vglb.evaluation import bench

    result = {"sim": lambda: bench.bench_sim(control_steps=args.steps), "collect": bench.bench_collect,
              "selector": bench.bench_selector}[args.what]()
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        for k, v in result.items():
            print(f"{k:26s} {v:.4g}" if isinstance(v, float) else f"{k:26s} {v}")


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="vglb", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    o = sub.add_parser("objects", help="list the configuration catalogue with counts per category")
    o.add_argument("--task", choices=("grasp", "push"), required=True)
    o.add_argument("--split", choices=("train", "test"), required=True)
    o.add_argument("--category")
    o.add_argument("--json", action="store_true")
    o.set_defaults(func=cmd_objects)

    r = sub.add_parser("render", help="write a picture of all views (rgb, depth, mask) of one config")
    r.add_argument("--task", choices=("grasp", "push"), default="grasp")
    r.add_argument("--split", choices=("train", "test"), default="test")
    r.add_argument("--index", type=int, default=0, help="config index (within --category if given)")
    r.add_argument("--category")
    r.add_argument("--mesh", help="a user mesh file (OBJ, STL, GLB, ...) to render instead of a config")
    r.add_argument("--scale", type=float, default=1.0, help="scale of --mesh")
    r.add_argument("--mass", type=float, help="mass of --mesh in kg (default: from volume)")
    r.add_argument("--views", choices=("paper", "original", "random"), default="paper")
    r.add_argument("--seed", type=int, default=0, help="seed of --views random")
    r.add_argument("--size", type=int, default=128)
    r.add_argument("--out", required=True)
    r.set_defaults(func=cmd_render)

    d = sub.add_parser("demo", help="the main job on embedded defaults")
    d.add_argument("--out", default="out/demo")
    d.add_argument("--seed", type=int, default=0)
    d.add_argument("--objects", type=int, default=6, help="unseen test objects to run")
    d.add_argument("--selector", help="a selector checkpoint (default: the shipped one)")
    d.set_defaults(func=cmd_demo)

    be = sub.add_parser("behaviors", help="list a task's behavior library with its parameters")
    be.add_argument("--task", choices=("grasp", "push"), required=True)
    be.add_argument("--json", action="store_true")
    be.set_defaults(func=cmd_behaviors)

    tb = sub.add_parser("train-behavior", help="learn one push behavior on its training subset (CEM or RL)")
    tb.add_argument("--task", choices=("push",), required=True)
    tb.add_argument("--subset", required=True, help="an E.2 subset: camera, keyboard_45, ..., general")
    tb.add_argument("--learner", choices=("cem", "rl"), default="cem",
                    help="cem: the push controller's parameters (the shipped library); rl: TD3/SAC + HER")
    tb.add_argument("--algo", choices=("td3", "sac"), default="td3", help="with --learner rl")
    tb.add_argument("--minutes", type=float, default=10.0, help="with --learner rl: CPU budget")
    tb.add_argument("--iterations", type=int, default=8)
    tb.add_argument("--population", type=int, default=12)
    tb.add_argument("--configs", type=int, default=8, help="configs per CEM iteration")
    tb.add_argument("--seed", type=int, default=0)
    tb.add_argument("--workers", type=int, default=1, help="processes scoring candidates")
    tb.add_argument("--out", help="cem: library file to add the behavior to (default: the shipped one); "
                                  "rl: PATH for PATH.zip and PATH.json (required)")
    tb.set_defaults(func=cmd_train_behavior)

    dm = sub.add_parser("demos", help="successful push-library demonstrations with camera frames (for BC)")
    dm.add_argument("--task", choices=("push",), required=True)
    dm.add_argument("--split", choices=("train", "test"), default="train")
    dm.add_argument("--out", required=True, help="directory, one file per config (run again to resume)")
    dm.add_argument("--tries", type=int, default=3, help="rollouts of each expert before giving up on a config")
    dm.add_argument("--limit", type=int, help="only the first N configs of the split")
    dm.add_argument("--workers", type=int, help="processes (default all cores)")
    dm.set_defaults(func=cmd_demos)

    tp = sub.add_parser("train-policy", help="train a single-policy push baseline by imitation (BC or DAgger)")
    tp.add_argument("--task", choices=("push",), required=True)
    tp.add_argument("--kind", choices=("bc", "dagger"), required=True,
                    help="bc: Abstract 3D + Image from --demos; dagger: Contextual 3D on --selector's 3D code")
    tp.add_argument("--out", required=True, help="checkpoint file to write")
    tp.add_argument("--demos", help="bc: demonstrations directory (vglb demos)")
    tp.add_argument("--view", choices=("front", "random"), default="front",
                    help="bc: train on the front camera (single view) or a random camera per demo (multi-view)")
    tp.add_argument("--epochs", type=int, default=8, help="bc")
    tp.add_argument("--selector", help="dagger: the push selector whose 3D encoder gives the context")
    tp.add_argument("--iterations", type=int, default=20, help="dagger")
    tp.add_argument("--episodes", type=int, default=15, help="dagger: rollouts per iteration")
    tp.add_argument("--limit", type=int, help="only the first N demos (bc) or training configs (dagger)")
    tp.add_argument("--seed", type=int, default=0)
    tp.set_defaults(func=cmd_train_policy)

    c = sub.add_parser("collect", help="run every behavior on every config of a split: the labels")
    c.add_argument("--task", choices=("grasp", "push"), required=True)
    c.add_argument("--split", choices=("train", "test"), required=True)
    c.add_argument("--out", required=True, help="dataset directory (run again to resume)")
    c.add_argument("--repeats", type=int, default=5)
    c.add_argument("--backend", choices=("local", "ray"), default="local")
    c.add_argument("--workers", type=int, help="processes (local) or CPUs (local Ray); default all cores")
    c.add_argument("--address", help="an existing Ray cluster (with --backend ray)")
    c.add_argument("--limit", type=int, help="only the first N configs of the split")
    c.add_argument("--source", choices=("ground_truth", "multiview"), default="ground_truth",
                   help="where behaviors get the object state from")
    c.add_argument("--extra-views", type=int, default=0, help="random views observed besides the paper's 5")
    c.set_defaults(func=cmd_collect)

    t = sub.add_parser("train", help="train the visual selector on a label dataset (CPU)")
    t.add_argument("--task", choices=("grasp", "push"), required=True)
    t.add_argument("--data", required=True, help="label dataset directory (vglb collect)")
    t.add_argument("--out", required=True, help="checkpoint file to write")
    t.add_argument("--epochs", type=int, default=30)
    t.add_argument("--batch", type=int, default=8)
    t.add_argument("--lr", type=float, default=1e-3)
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--soft-labels", action="store_true", help="fit success rates instead of 1[rate >= 0.8]")
    t.add_argument("--config", choices=("default", "original"), default="default",
                   help="selector sizes: ours, or the original's 64^3 scene grid and 32^3 crop")
    t.add_argument("--encoder", choices=("3d", "2d"), default="3d",
                   help="3d: features lifted to a 3D grid (the paper's selector); 2d: per-view crops (its baseline)")
    t.add_argument("--behaviors", choices=("all", "top"), default="all", help="top: the 18 top grasps only (grasp)")
    t.add_argument("--aux-occupancy", type=float, default=0.0,
                   help="weight of the occupancy self-supervision loss (3d encoder; 0: off)")
    t.add_argument("--train-views", choices=("all", "front"), default="all",
                   help="all: random subsets of every observed view; front: the 0-degree view only")
    t.add_argument("--turn-augment", type=float, default=0.0, metavar="P",
                   help="fraction of samples seen with the world turned by k x 30 deg, centre-grasp labels turned too")
    t.add_argument("--goal-frame", action="store_true",
                   help="lift into the goal's frame (x from the object to the goal), e.g. for pushing (3d encoder)")
    t.add_argument("--min-views", type=int, default=2)
    t.add_argument("--max-views", type=int, default=5)
    t.add_argument("--test-data", help="another label dataset to report the offline metric on")
    t.set_defaults(func=cmd_train)

    e = sub.add_parser("evaluate", help="select and execute behaviors on a split, beside the baselines")
    e.add_argument("--task", choices=("grasp", "push"), required=True)
    e.add_argument("--split", choices=("train", "test"), default="test")
    e.add_argument("--selector", required=True, help="the 3D selector's checkpoint (vglb train)")
    e.add_argument("--selector-2d", help="the 2D baseline's checkpoint (vglb train --encoder 2d)")
    e.add_argument("--selector-top", help="the top-grasps-only checkpoint (vglb train --behaviors top)")
    e.add_argument("--extra", action="append", metavar="NAME=CKPT", help="more selectors to run beside")
    e.add_argument("--policy", action="append", metavar="NAME=CKPT",
                   help="push: a single-policy baseline (vglb train-policy), e.g. abstract_3d_image=bc.pt")
    e.add_argument("--labels", help="the split's label dataset: the oracle row and the offline metric")
    e.add_argument("--train-labels", help="the train split's labels: the best fixed behavior is chosen on them "
                                          "(default: as the --selector checkpoint recorded it)")
    e.add_argument("--out", required=True, help="output directory (run again to resume)")
    e.add_argument("--protocols", default="random,unseen,front", help="view protocols, comma-separated")
    e.add_argument("--views", type=int, default=3, help="cameras per config (random and unseen protocols)")
    e.add_argument("--limit", type=int, help="only the first N configs of the split")
    e.add_argument("--spread", type=int, metavar="N",
                   help="N configs evenly spaced through the split (every category; e.g. a train-split check)")
    e.add_argument("--source", choices=("multiview", "ground_truth"),
                   help="where the behaviors get the object state from (default: multiview for grasp, "
                        "ground_truth for push: push behaviors are closed loop)")
    e.add_argument("--workers", type=int, help="processes (default all cores)")
    e.add_argument("--videos", type=int, default=2, help="videos of this many successes and failures")
    e.set_defaults(func=cmd_evaluate)

    ds = sub.add_parser("dataset", help="inspect a label dataset")
    ds_sub = ds.add_subparsers(dest="action", required=True, parser_class=_Parser)
    di = ds_sub.add_parser("info", help="schema, counts and the per-behavior success table")
    di.add_argument("dir")
    di.add_argument("--json", action="store_true")
    di.set_defaults(func=cmd_dataset)

    b = sub.add_parser("bench", help="benchmarks")
    b.add_argument("what", choices=("sim", "collect", "selector"))
    b.add_argument("--json", action="store_true")
    b.add_argument("--steps", type=int, default=3000, help="control steps to time")
    b.set_defaults(func=cmd_bench)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.func(args)
    except VglbError as err:
        print(f"vglb: error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
