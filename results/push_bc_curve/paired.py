"""Two runs of results/push_bc_curve/ on the same configs, paired per protocol:

    python results/push_bc_curve/paired.py RUN_A[:METHOD] RUN_B[:METHOD]

RUN: a folder under results/push_bc_curve/ (e.g. demos964/front_paper_all); METHOD: the
`--policy` name in its records (default abstract_3d_image). Prints each protocol's success of
both, the configs solved by one only and the exact McNemar p. Episode seeds depend on the
method's name, so only runs under the same name share their seeds.
"""
import argparse

from curve_table import HERE, outcomes, paired_test


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs=2, metavar="RUN[:METHOD]")
    args = parser.parse_args()
    runs = [(run.partition(":")[0], run.partition(":")[2] or "abstract_3d_image") for run in args.runs]
    a, b = (outcomes(HERE / folder, method) for folder, method in runs)
    for protocol in a:
        try:
            test = paired_test(a[protocol], b.get(protocol, {}))
        except ValueError:
            raise SystemExit(f"protocol {protocol}: the two runs cover other configs") from None
        n = len(a[protocol])
        print(f"{protocol}: {sum(a[protocol].values()) / n:.3f} vs {sum(b[protocol].values()) / n:.3f},"
              f" only first {test['only_first']} / only second {test['only_second']}, McNemar p = {test['p']:.3f}")


if __name__ == "__main__":
    main()
