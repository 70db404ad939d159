"""The `vglb` command: a thin dispatcher over vglb.commands (one module per command).

User mistakes get one line on stderr and exit code 2; Ctrl-C stops with a line saying how to
resume, exit code 130."""
from __future__ import annotations

import argparse
import sys

from vglb.commands import COMMANDS
from vglb.errors import VglbError


class _Parser(argparse.ArgumentParser):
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
    try:
        args.func(args)
    except VglbError as err:
        print("vglb: error: " + " ".join(str(err).split()), file=sys.stderr)  # one line, whatever it quotes
        return 2
    except KeyboardInterrupt:
        print("vglb: interrupted; finished work is kept: run the same command again to resume", file=sys.stderr)
        return 130
    except OSError as err:  # the file system said no (permissions, a full disk, a path that is a directory)
        where = f": {err.filename}" if err.filename else ""
        print(f"vglb: error: {err.strerror or err}{where}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
