from vglb.commands.common import add_device, refuse_given
from vglb.errors import VglbError
from vglb.paths import check_output_checkpoint
from vglb.settings import HEADS, POLICY_KINDS, STATE_KINDS, VIEW_KINDS, TrainPolicySettings

NAME, HELP = "train-policy", "train a single-policy push baseline by imitation (BC or DAgger)"
D = TrainPolicySettings


def add_arguments(p) -> None:
    p.add_argument("--task", choices=("push",), required=True, help="the task (the policies are push's)")
    p.add_argument("--kind", choices=POLICY_KINDS, required=True,
                   help="bc: Abstract 3D + Image from --demos; dagger: Contextual 3D on --selector's 3D code")
    p.add_argument("--out", required=True, help="checkpoint file to write")
    p.add_argument("--demos", help="bc: demonstrations directory (vglb demos)")
    p.add_argument("--view", choices=VIEW_KINDS, default=D.view,
                   help="bc: train on the front camera (single view) or a random camera per demo (multi-view)")
    p.add_argument("--head", choices=HEADS, default=D.head,
                   help="the paper's action head, or a phase classifier with an action per phase")
    p.add_argument("--epochs", type=int, default=D.epochs, help="bc: passes over the demonstrations")
    p.add_argument("--shift", type=int, default=D.shift,
                   help="bc: move each training image by up to this many pixels (augmentation; 0: none)")
    p.add_argument("--state", choices=STATE_KINDS, default=D.state,
                   help="bc: read all of the state input (the paper's, with the object's size) or all but the "
                        "object's extent (no_extent: the image must show it; a diagnostic for Table 3)")
    p.add_argument("--selector", help="dagger: the push selector whose 3D encoder gives the context")
    p.add_argument("--iterations", type=int, default=D.iterations, help="dagger: iterations (rollouts, then training)")
    p.add_argument("--episodes", type=int, default=D.episodes, help="dagger: rollouts per iteration")
    p.add_argument("--mix", type=float, default=D.mix, help="dagger: the expert acts with probability MIX^iteration")
    p.add_argument("--hidden", default=",".join(map(str, D.hidden)),
                   help="dagger: the MLP's two layer widths, comma-separated (E.5: 64,32)")
    p.add_argument("--limit", type=int, help="only N demos, drawn with --seed (bc), or the first N training configs (dagger)")
    p.add_argument("--seed", type=int, default=D.seed, help="seed of the weights, the demos drawn and the rollouts")
    add_device(p)


BC_FLAGS = ("--demos", "--view", "--epochs", "--shift", "--state", "--device")
DAGGER_FLAGS = ("--selector", "--iterations", "--episodes", "--mix", "--hidden")  # its small MLP trains on the CPU


def run(args) -> None:
    from vglb.baselines.imitation import TrainPolicyJob, train_policy
    from vglb.baselines.policies import POLICY_FORMAT

    refuse_given(args, DAGGER_FLAGS if args.kind == "bc" else BC_FLAGS, f"is not used by --kind {args.kind}")

    out = check_output_checkpoint(args.out, POLICY_FORMAT, "push policy")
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
