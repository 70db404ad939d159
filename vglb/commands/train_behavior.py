from pathlib import Path

from vglb.commands.common import add_runner, output_file, refuse_given, runner
from vglb.errors import VglbError, check_int
from vglb.paths import check_output_checkpoint
from vglb.settings import ALGOS, SUBSETS

NAME, HELP = "train-behavior", "learn one push behavior on its training subset (CEM or RL)"


def add_arguments(p) -> None:
    p.add_argument("--task", choices=("push",), required=True, help="the task (learned behaviors are push's)")
    p.add_argument("--subset", required=True, choices=SUBSETS, metavar="SUBSET",
                   help="an E.2 subset: " + ", ".join(SUBSETS))
    p.add_argument("--learner", choices=("cem", "rl"), default="cem",
                   help="cem: the push controller's parameters (the shipped library); rl: TD3/SAC + HER")
    p.add_argument("--algo", choices=ALGOS, default="td3", help="with --learner rl")
    p.add_argument("--minutes", type=float, default=8.0, help="with --learner rl: CPU budget")
    p.add_argument("--envs", type=int, default=8, help="with --learner rl: envs stepped side by side in the process")
    p.add_argument("--grad-ratio", type=float, default=0.25,
                   help="with --learner rl: gradient steps per env step collected")
    p.add_argument("--near-start", type=float, default=0.5,
                   help="with --learner rl: fraction of training episodes that start with the hand near the object")
    p.add_argument("--expert-episodes", type=float, default=0.0,
                   help="with --learner rl: fraction of training episodes acted by the config's library expert "
                        "(demonstrations in the replay buffer)")
    p.add_argument("--demo-weight", type=float, default=4.0,
                   help="with --expert-episodes: weight of the actor's behavior-cloning loss on the expert steps")
    p.add_argument("--patience", type=int, default=15,
                   help="with --learner rl: epochs without improvement (after the 100th) before stopping (E.3: 15)")
    p.add_argument("--iterations", type=int, default=8, help="with --learner cem: CEM iterations")
    p.add_argument("--population", type=int, default=12, help="with --learner cem: candidates per CEM iteration")
    p.add_argument("--configs", type=int, default=8, help="with --learner cem: configs per CEM iteration")
    p.add_argument("--seed", type=int, default=0, help="the learner's seed")
    add_runner(p, "processes scoring CEM candidates")
    p.add_argument("--out", help="cem: library file to add the behavior to (default: the shipped one); "
                                 "rl: PATH for PATH.pt (the policy) and PATH.json (its summary) (required)")


RL_FLAGS = ("--algo", "--minutes", "--envs", "--grad-ratio", "--near-start", "--expert-episodes", "--demo-weight",
            "--patience")
CEM_FLAGS = ("--iterations", "--population", "--configs", "--backend", "--workers", "--address")


def run(args) -> None:
    from vglb.baselines.rl import train_rl
    from vglb.behaviors.push import LIBRARY_FILE
    from vglb.behaviors.push_train import behavior_name, cem, read_library_file, save_behavior

    if args.learner == "rl":
        refuse_given(args, CEM_FLAGS, "is for --learner cem")
        if not args.expert_episodes:
            refuse_given(args, ("--demo-weight",), "weighs the expert steps: give --expert-episodes too")
    else:
        refuse_given(args, RL_FLAGS, "is for --learner rl")
    check_int("--seed", args.seed, 0, 2**32 - 1)
    if args.learner == "rl":
        if args.out is None:
            raise VglbError("an RL behavior is not added to the library: give --out PATH (PATH.pt and PATH.json)")
        from vglb.baselines.rl import RL_FORMAT

        if not args.out.strip() or Path(args.out).is_dir():
            raise VglbError(f"--out {args.out!r} must be a file path PATH (for PATH.pt and PATH.json), not a directory")
        check_output_checkpoint(Path(args.out).with_suffix(".pt"), RL_FORMAT, "RL push policy")
        if Path(args.out).with_suffix(".json").is_file() and not Path(args.out).with_suffix(".pt").is_file():
            raise VglbError(f"{Path(args.out).with_suffix('.json')} exists without its policy; give another --out")
        s = train_rl(args.subset, args.out, algo=args.algo, minutes=args.minutes, seed=args.seed, n_envs=args.envs,
                     grad_ratio=args.grad_ratio, patience=args.patience, near_start=args.near_start,
                     expert_episodes=args.expert_episodes, demo_weight=args.demo_weight)
        print(f"wrote {Path(args.out).with_suffix('.pt')}: {s['algo']} on {args.subset}, success on {s['measured_on']} "
              f"of the subset's {s['subset_configs']} configs {s['success']:.3f}, {s['env_steps']} env steps, "
              f"{s['cpu_seconds']:.0f} CPU-s (stopped: {s['stopped']})")
        return
    out = output_file(args.out if args.out is not None else LIBRARY_FILE, (".json",))
    read_library_file(out)  # an existing --out must be a push library: checked before minutes of CEM
    entry = cem(args.subset, iterations=args.iterations, population=args.population, configs=args.configs,
                seed=args.seed, runner=runner(args))
    path = save_behavior(entry, Path(out))
    s = entry["success"]
    print(f"wrote {behavior_name(args.subset)} to {path}: success on {entry['measured_on']} of the subset's "
          f"{entry['subset_configs']} configs {s['learned']:.3f} (untrained {s['untrained']:.3f}), "
          f"{entry['cpu_seconds']:.0f} s")
