"""The ``hpp-irrt`` command: the parser, logging, error handling and exit codes.

Each subcommand lives in its own module (``plan``, ``interactive``, ``replay``, ``animate``,
``bench``), which registers its parser and runs it. Results go to standard output; diagnostics
go through ``logging`` to standard error (``-v`` for more, ``-vv`` for debugging). Bad input
is a one- or two-line ``error:`` message and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from collections.abc import Sequence

from ..errors import HppIrrtError
from . import animate, bench, interactive, locomotion, plan, replay
from .common import (
    EXIT_BAD_INPUT,
    EXIT_CODES_HELP,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    HelpFormatter,
    Parser,
)

log = logging.getLogger("hpp_irrt.cli")

#: The subcommand modules, in the order of ``--help``.
SUBCOMMANDS = (plan, interactive, replay, animate, locomotion, bench)


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="hpp-irrt",
        description="Interactive motion planning on Pinocchio and Coal",
        epilog=EXIT_CODES_HELP,
        formatter_class=HelpFormatter,
    )
    parser.add_argument(
        "-v", "--verbose", action="count", default=0, help="more diagnostics (-vv: debug)"
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for module in SUBCOMMANDS:
        module.register(sub)
    for choice in sub.choices.values():
        choice.epilog = EXIT_CODES_HELP
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``hpp-irrt`` with ``argv`` (default: the process's); returns the exit code."""
    started = time.perf_counter()
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # --help (0) or a usage error (2, already printed)
        return int(exc.code or 0)
    args.started = started
    logging.basicConfig(
        level=logging.WARNING - 10 * min(args.verbose, 2),
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        return int(args.func(args))
    except HppIrrtError as exc:
        log.debug("bad input", exc_info=True)
        sys.stderr.write(f"error: {exc}\n")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        sys.stderr.write("interrupted\n")
        return EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - a bug: one line, the traceback with -v
        if args.verbose:
            log.exception("unexpected error")
        sys.stderr.write(
            f"error: unexpected {type(exc).__name__}: {exc} (a bug in hpp-irrt; rerun with -v "
            "for the traceback)\n"
        )
        return EXIT_INTERNAL


if __name__ == "__main__":
    sys.exit(main())
