from vglb.baselines.experts import STATE_KINDS
from vglb.baselines.imitation import KINDS, TrainPolicyJob, train_policy
from vglb.commands.common import add_device, output_file
from vglb.errors import VglbError

NAME, HELP = "train-policy", "train a single-policy push baseline by imitation (BC or DAgger)"
D = TrainPolicyJob


def add_arguments(p) -> None:
    p.add_argument("--task", choices=("push",), required=True)
    p.add_argument("--kind", choices=KINDS, required=True,
                   help="bc: Abstract 3D + Image from --demos; dagger: Contextual 3D on --selector's 3D code")
    p.add_argument("--out", required=True, help="checkpoint file to write")
    p.add_argument("--demos", help="bc: demonstrations directory (vglb demos)")
    p.add_argument("--view", choices=("front", "random"), default=D.view,
                   help="bc: train on the front camera (single view) or a random camera per demo (multi-view)")
    p.add_argument("--head", choices=("paper", "phased"), default=D.head,
                   help="the paper's action head, or a phase classifier with an action per phase")
    p.add_argument("--epochs", type=int, default=D.epochs, help="bc")
    p.add_argument("--shift", type=int, default=D.shift,
                   help="bc: move each training image by up to this many pixels (augmentation; 0: none)")
    p.add_argument("--state", choices=STATE_KINDS, default=D.state,
                   help="bc: read all of the state input (the paper's, with the object's size) or all but the "
                        "object's extent (no_extent: the image must show it; a diagnostic for Table 3)")
    p.add_argument("--selector", help="dagger: the push selector whose 3D encoder gives the context")
    p.add_argument("--iterations", type=int, default=D.iterations, help="dagger")
    p.add_argument("--episodes", type=int, default=D.episodes, help="dagger: rollouts per iteration")
    p.add_argument("--mix", type=float, default=D.mix, help="dagger: the expert acts with probability MIX^iteration")
    p.add_argument("--hidden", default=",".join(map(str, D.hidden)),
                   help="dagger: the MLP's two layer widths, comma-separated (E.5: 64,32)")
    p.add_argument("--limit", type=int, help="only N demos, drawn with --seed (bc), or the first N training configs (dagger)")
    p.add_argument("--seed", type=int, default=D.seed)
    add_device(p)


def run(args) -> None:
    out = output_file(args.out)
    job = TrainPolicyJob(kind=args.kind, out=str(out), demos=args.demos, view=args.view, head=args.head, epochs=args.epochs,
                         selector=args.selector, iterations=args.iterations, episodes=args.episodes, mix=args.mix,
                         hidden=_widths(args.hidden), limit=args.limit, shift=args.shift, state=args.state,
                         seed=args.seed, device=args.device)
    r = train_policy(job)
    print(f"wrote {args.out} ({args.kind}, {r['cpu_seconds']:.0f} CPU-s)")


def _widths(text: str) -> tuple:
    try:
        return tuple(int(w) for w in text.split(","))
    except ValueError:
        raise VglbError(f"--hidden must be comma-separated layer widths such as 64,32, got {text!r}") from None
