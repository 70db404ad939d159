"""Convert RL push policies saved as stable-baselines3 zips (train_rl before its policy file)
into vglb's RL policy file, without unpickling anything:

    python -m vglb.baselines.convert_sb3 results/push_rl_demos/general_td3_rerun.zip [MORE.zip ...]

writes PATH.pt beside each PATH.zip (PATH.json, its training summary, must be beside it), for
`vglb evaluate --task push --policy abstract_3d_rl=PATH.pt`. Loading an SB3 zip (its `load`)
unpickles parts of it, so a crafted zip runs any code; this reads only the zip's policy.pth
(torch.load with weights_only=True) and plain JSON fields of its `data`, never the base64
pickles beside them (vglb.baselines.rl.convert_sb3_zip). The zip itself is left in place.
"""
from __future__ import annotations

import argparse
import sys

from vglb.errors import VglbError


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m vglb.baselines.convert_sb3", description=__doc__.split("\n\n")[0])
    p.add_argument("zips", nargs="+", metavar="PATH.zip", help="SB3 zips written by train_rl (PATH.json beside each)")
    args = p.parse_args(argv)
    from vglb.baselines.rl import convert_sb3_zip, load_policy

    for src in args.zips:
        try:
            out = convert_sb3_zip(src)
            _, summary = load_policy(out)  # read back as evaluate will
        except VglbError as err:
            print("error: " + " ".join(str(err).split()), file=sys.stderr)
            return 2
        print(f"wrote {out}: {summary['algo']} on {summary['subset']} (from {src})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
