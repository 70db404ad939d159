"""User-facing errors: the CLI prints their message on one line and exits with code 2."""


class VglbError(ValueError):
    """A mistake in what the user asked for (bad name, index, file or value)."""


class ObjectNotSeen(VglbError):
    """The cameras do not see the object: nothing to estimate or select from. In an evaluation
    this is an outcome of the camera placement (scored as a failure), not a mistake."""


def check_int(name: str, value, lo: int, hi: int | None = None) -> int:
    """`value` as a whole number within lo..hi (hi None: no upper bound), or a VglbError naming it."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise VglbError(f"{name} must be a whole number, got {value!r}")
    if value < lo or (hi is not None and value > hi):
        want = f"{lo}..{hi}" if hi is not None else f"at least {lo}"
        raise VglbError(f"{name} must be {want}, got {value}")
    return value


def check_float(name: str, value, lo: float, hi: float | None = None, lo_open: bool = False) -> float:
    """`value` as a finite number within [lo, hi] ((lo, hi] with lo_open), or a VglbError naming it."""
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise VglbError(f"{name} must be a number, got {value!r}") from None
    low_ok = x > lo if lo_open else x >= lo
    if not (x == x and abs(x) != float("inf")) or not low_ok or (hi is not None and x > hi):
        want = f"{'(' if lo_open else '['}{lo}, {hi if hi is not None else 'inf'}{']' if hi is not None else ')'}"
        raise VglbError(f"{name} must be a finite number in {want}, got {value!r}")
    return x
