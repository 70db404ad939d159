import json

NAME, HELP = "physics-facts", "the simulated hand's standard probes beside the Franka Hand's limits"


def add_arguments(p) -> None:
    p.add_argument("--json", action="store_true", help="print JSON instead of a table")


def run(args) -> None:
    from vglb.sim.physics import physics_facts

    facts = physics_facts()
    if args.json:
        print(json.dumps(facts, indent=1))
        return
    for k, v in facts.items():
        t = facts["targets"].get(k)
        if k == "targets":
            continue
        if t is None:
            want = ""
        elif "min" not in t:
            want = "  target: a collision reflex" if k == "collision_threshold_n" else "  target: a guard stop, no reflex"
        else:
            lo, hi = t["min"], t["max"]
            want = f"  target {lo}..{hi}" if lo is not None else f"  target <= {hi}"
        print(f"{k:24s} {'none' if v is None else v}{want}{'' if t is None else ('  met' if t['met'] else '  NOT met')}")
