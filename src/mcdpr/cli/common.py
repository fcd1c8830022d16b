"""What every subcommand shares: the one-line-error parser, argument types, loading and progress."""

from __future__ import annotations

import argparse
import sys

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


class UsageError(Exception):
    pass


class Parser(argparse.ArgumentParser):
    """An argparse parser whose errors are one line, ``mcdpr: error: …``, and exit code 2."""

    def error(self, message):
        command = self.prog.removeprefix("mcdpr").strip()
        where = f"{command}: " if command else ""
        raise UsageError(f"mcdpr: error: {where}{message} (see '{self.prog} --help')")


def finite(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if value != value or value in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value


def positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if value < 1 or value > 20_000:
        raise argparse.ArgumentTypeError(f"must be between 1 and 20000, got {value}")
    return value


def load_robot_arg(path, *, warn: bool = True):
    """Load a robot file; its physical sanity warnings (`mcdpr.analysis.sanity`) go to stderr."""
    from mcdpr.model.file import load_robot

    robot = load_robot(path)
    if warn:
        from mcdpr.analysis.sanity import robot_warnings

        for warning in robot_warnings(robot):
            print(f"mcdpr: warning: {path}: {warning}", file=sys.stderr)
    return robot


def progress_bar(label: str, unit: str = "poses"):
    """A progress callback on stderr (`mcdpr.cli.long_work.Progress`): a bar on a terminal, else a
    line every few seconds."""
    from mcdpr.cli.long_work import progress_reporter

    return progress_reporter(label, unit=unit)
