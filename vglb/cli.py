"""The `vglb` command: a thin dispatcher over vglb.commands (one module per command).

User mistakes get one line on stderr and exit code 2; Ctrl-C stops with a line saying how to
resume, exit code 130."""
from __future__ import annotations

import argparse
import errno
import sys
import warnings

from vglb.commands import COMMANDS
from vglb.commands.common import check_shared_flags
from vglb.errors import VglbError


class _HelpFormatter(argparse.HelpFormatter):
    """Each option's help ends with its default, where it has one (not None or False) that the
    help does not already speak of."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        if (default is None or default is False or default is argparse.SUPPRESS or action.nargs == 0
                or not action.option_strings or "default" in text):
            return text
        return f"{text} (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    """No abbreviated options (--sel is not --selector), defaults shown in the help."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("allow_abbrev", False)
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

    def parse_known_args(self, args=None, namespace=None):
        """As argparse's, and `given_flags`: the options on the command line (with no abbreviations,
        each is its full name), so that a command can refuse one that would have no effect."""
        args = sys.argv[1:] if args is None else list(args)
        namespace, extras = super().parse_known_args(args, namespace)
        words = args[:args.index("--")] if "--" in args else args
        given = [w.partition("=")[0] for w in words if w.startswith("--")]
        for flag in sorted(set(given)):  # a repeated flag: argparse would keep the last silently
            action = self._option_string_actions.get(flag)
            if given.count(flag) > 1 and action is not None and not isinstance(action, argparse._AppendAction):
                self.error(f"{flag} is given {given.count(flag)} times; give it once")
        namespace.given_flags = set(getattr(namespace, "given_flags", ())) | set(given)
        return namespace, extras

    def error(self, message):  # one clear line instead of usage + error
        print(f"vglb: error: {message} (see 'vglb --help')", file=sys.stderr)
        sys.exit(2)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="vglb", description="vglb: a visually-grounded library of behaviors for robot manipulation "
                                         "of diverse objects from any camera placement")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for cmd in COMMANDS:
        c = sub.add_parser(cmd.NAME, help=cmd.HELP)
        cmd.add_arguments(c)
        c.set_defaults(func=cmd.run)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    with warnings.catch_warnings():
        if not sys.warnoptions:  # a library's warning is no message for a user (python -W or PYTHONWARNINGS shows them)
            warnings.simplefilter("ignore")
        return _run(args)


def _run(args) -> int:
    try:
        check_shared_flags(args)  # before any work
        args.func(args)
    except VglbError as err:
        print("vglb: error: " + " ".join(str(err).split()), file=sys.stderr)  # one line, whatever it quotes
        return 2
    except KeyboardInterrupt:
        print("vglb: interrupted; finished work is kept: run the same command again to resume", file=sys.stderr)
        return 130
    except OSError as err:  # the file system said no (permissions, a full disk, a path that is a directory)
        where = f": {err.filename}" if err.filename else ""
        then = "; free some space and run the same command again to resume" if err.errno == errno.ENOSPC else ""
        print(f"vglb: error: {err.strerror or err}{where}{then}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
