"""What every subcommand shares: the one-line-error parser, argument types, loading and progress."""

from __future__ import annotations

import argparse
import sys
import time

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


def load_robot_arg(path):
    from mcdpr.model.file import load_robot

    return load_robot(path)


def progress_bar(label: str):
    """A progress callback drawing on stderr when it is a terminal, else None."""
    if not sys.stderr.isatty():
        return None
    start = time.perf_counter()

    def show(done: int, total: int):
        width = 30
        filled = int(width * done / total)
        rate = done / max(time.perf_counter() - start, 1e-9)
        end = "\n" if done >= total else ""
        sys.stderr.write(
            f"\r{label} [{'#' * filled}{'.' * (width - filled)}] {done}/{total} ({rate:,.0f} poses/s){end}"
        )
        sys.stderr.flush()

    return show
