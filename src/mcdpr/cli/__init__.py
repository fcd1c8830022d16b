"""The ``mcdpr`` command line: thin subcommands over the library.

User errors print one line on stderr and exit with code 2; outputs are written only when
complete. Heavy imports happen inside the commands, so ``--help`` is instant. Each module of
`COMMAND_MODULES` adds its subcommands with ``register(subparsers)``.
"""

from __future__ import annotations

import argparse
import sys
from importlib import import_module

from mcdpr.cli.common import EXIT_INTERRUPTED, EXIT_USAGE, Parser, UsageError

COMMAND_MODULES = (
    "mcdpr.cli.commands",
    "mcdpr.cli.view",
    "mcdpr.cli.place",
    "mcdpr.cli.deploy",
    "mcdpr.cli.replan",
    "mcdpr.cli.sweep",
)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(prog="mcdpr", description="Wrench-feasibility analysis of mobile cable-driven parallel robots.")
    parser.add_argument("--version", action="version", version="mcdpr 0.1.0")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=Parser)
    for name in COMMAND_MODULES:
        import_module(name).register(sub)
    return parser


def main(argv=None) -> int:
    """Run the command line; returns the exit code."""
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
        from mcdpr.errors import McdprError

        try:
            return args.run(args)
        except McdprError as error:
            print(f"mcdpr: error: {error}", file=sys.stderr)
            return EXIT_USAGE
    except UsageError as error:
        print(error, file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("mcdpr: interrupted; no output written", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader of our standard output went away (as with `| head`): stop quietly.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1


if __name__ == "__main__":
    sys.exit(main())
