"""What the subcommands share: exit codes, the output helper, argument types, output files
checked before the work and never lost after it, and the live progress line.

Subcommand modules import this module and never each other.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import math
import os
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from ..errors import HppIrrtError, ProblemError
from ..scene_generators import parameter_value

log = logging.getLogger("hpp_irrt.cli")

#: Exit codes of ``hpp-irrt`` (the same for every subcommand).
EXIT_OK = 0  # solved (plan, interactive), reproduced (replay), done (animate, bench)
EXIT_NOT_SOLVED = 1  # not solved within the limits; replay: the tree differs
EXIT_BAD_INPUT = 2  # bad input or usage (argparse's errors too); nothing was run
EXIT_OUTPUT_MOVED = 3  # an output could not be written where asked: written elsewhere, said where
EXIT_INTERNAL = 4  # an unexpected error (a bug in hpp-irrt): one line, -v for the traceback
EXIT_INTERRUPTED = 130  # Ctrl-C (outputs of what was done are still written)

EXIT_CODES_HELP = """\
exit codes: 0 solved / done, 1 not solved (replay: different tree), 2 bad input or usage,
3 an output could not be written where asked (written elsewhere, the message says where),
4 unexpected error (a bug: rerun with -v for the traceback), 130 interrupted (Ctrl-C)"""


class CliError(HppIrrtError):
    """Bad input found by the command line itself (an option, an output path)."""


def out(text: str) -> None:
    """Write a result line to standard output (the command's product; logs go to stderr)."""
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


# -- parser --------------------------------------------------------------------------------------


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Descriptions as written, and each option's default in its help (when it has one)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            "%(default)" in text
            or default is None
            or default is False
            or default is argparse.SUPPRESS
            or default == []
            or not action.option_strings
        ):
            return text
        return f"{text} (default: %(default)s)"


class Parser(argparse.ArgumentParser):
    """argparse, with usage errors in two lines (the error, where to get help) and exit 2."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", HelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str):  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message}\nsee `{self.prog} --help`\n")


def seed(text: str) -> int:
    """A seed: an integer >= 0 (numpy's generators take no negative seed)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {value}")
    return value


def positive_float(text: str) -> float:
    """A finite number > 0 (a time limit, a frame rate)."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text!r}") from None
    if not (value > 0 and math.isfinite(value)):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text}")
    return value


def parameter(text: str) -> tuple[str, float | int | str]:
    """``hole_size=0.3`` → ``("hole_size", 0.3)`` (numbers parsed)."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip() or not value.strip():
        raise argparse.ArgumentTypeError(f"expects NAME=VALUE (e.g. hole_size=0.3), got {text!r}")
    return key.strip(), parameter_value(value.strip())


def parse_parameters(items: Sequence[str | tuple[str, Any]]) -> dict[str, float | int | str]:
    """``["hole_size=0.3"]`` (or parsed pairs) → ``{"hole_size": 0.3}``."""
    pairs = [parameter(item) if isinstance(item, str) else item for item in items]
    return dict(pairs)


def add_problem_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of the subcommands that solve a problem."""
    parser.add_argument("--problem", required=True, help="shipped problem name or TOML file")
    parser.add_argument(
        "--param",
        type=parameter,
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="scene generator parameter, repeatable (e.g. hole_size=0.3)",
    )
    parser.add_argument("--seed", type=seed, default=0, help="seed of the planner (>= 0)")
    parser.add_argument(
        "--time-limit", type=positive_float, default=10.0, help="planning time limit, s (> 0)"
    )
    parser.add_argument("--json", help="write the run record (figures and path) to this file")
    parser.add_argument("--html", help="write a standalone meshcat replay to this file")
    add_quiet_argument(parser)


def add_quiet_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "-q", "--quiet", action="store_true", help="no live progress line on the terminal"
    )


def load_cli_problem(args: argparse.Namespace, needs_goal: str | None = None):
    """The problem of ``--problem`` / ``--param``; ``needs_goal`` names a planner that needs a
    goal, refused at once if the problem has none (rather than from inside the planner)."""
    from ..problem import load_problem

    problem = load_problem(args.problem, parse_parameters(args.param))
    if needs_goal and getattr(problem, "q_goal", None) is None:
        raise ProblemError(
            f"{args.problem}: the problem has no [goal], and {needs_goal} needs one "
            "(add a [goal] table to the problem file)"
        )
    return problem


# -- output files --------------------------------------------------------------------------------


def check_output_file(option: str, value: str | os.PathLike | None) -> Path | None:
    """Check, before any work, that ``value`` can be written (``None``: no such output).

    Raises :class:`CliError` naming the option, the path and what is wrong.
    """
    if value is None:
        return None
    path = Path(value).expanduser().absolute()
    if path.is_dir():
        raise CliError(f"{option} {value}: is a directory; give a file name")
    folder = path.parent
    if not folder.is_dir():
        what = "is not a directory" if folder.exists() else "does not exist"
        raise CliError(f"{option} {value}: {folder} {what}")
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=f".{path.name}.", suffix=".probe"):
            pass
    except OSError as exc:
        raise CliError(f"{option} {value}: cannot write in {folder}: {exc.strerror}") from None
    if path.exists() and not os.access(path, os.W_OK):
        raise CliError(f"{option} {value}: the file exists and cannot be overwritten")
    return path


def check_output_folder(option: str, value: str | os.PathLike) -> Path:
    """Check, before any work, that folder ``value`` exists or can be made, and is writable."""
    path = Path(value).expanduser().absolute()
    if path.exists() and not path.is_dir():
        raise CliError(f"{option} {value}: is a file, not a folder")
    existing = next(p for p in (path, *path.parents) if p.exists())
    if not existing.is_dir():
        raise CliError(f"{option} {value}: {existing} is a file, not a folder")
    try:
        with tempfile.NamedTemporaryFile(dir=existing, prefix=".hpp-irrt.", suffix=".probe"):
            pass
    except OSError as exc:
        raise CliError(f"{option} {value}: cannot write in {existing}: {exc.strerror}") from None
    return path


@dataclasses.dataclass
class Outputs:
    """Writes a command's output files; a failing write never loses the finished result.

    :meth:`write` tries the asked path, and if that fails writes the output into a fresh
    rescue folder of the temporary directory and says where (``moved`` is then set).
    """

    moved: bool = False
    rescue: Path | None = None

    def write(self, option: str, target: Path, writer: Callable[[Path], Any]) -> Path | None:
        try:
            writer(target)
        except OSError as exc:
            if self.rescue is None:
                self.rescue = Path(tempfile.mkdtemp(prefix="hpp-irrt-rescue-"))
            fallback = self.rescue / target.name
            self.moved = True
            try:
                writer(fallback)
            except OSError as again:
                log.error(
                    "could not write %s %s (%s), nor %s (%s)", option, target, exc, fallback, again
                )
                return None
            why = exc.strerror or exc
            log.error("could not write %s %s (%s): wrote it to %s", option, target, why, fallback)
            out(f"wrote {fallback} (instead of {target})")
            return fallback
        out(f"wrote {target}")
        return target

    def exit_code(self, code: int) -> int:
        """``code``, or :data:`EXIT_OUTPUT_MOVED` if an output went elsewhere."""
        return EXIT_OUTPUT_MOVED if self.moved and code in (EXIT_OK, EXIT_NOT_SOLVED) else code

    def run_exit_code(self, record: Any) -> int:
        """The exit code of a planning run: interrupted, solved or not (outputs moved)."""
        if record.termination == "KeyboardInterrupt":
            return EXIT_INTERRUPTED
        return self.exit_code(EXIT_OK if record.solved else EXIT_NOT_SOLVED)


# -- live progress -------------------------------------------------------------------------------


class Progress:
    """A live line on standard error while a planner runs: elapsed time of the time limit,
    iterations, nodes (tqdm). Off when standard error is not a terminal, or with ``--quiet``.

    Args:
        planner: returns the running planner (``None`` before it starts).
        time_limit: the run's time limit, s (the bar's length).
        enabled: ``False`` for ``--quiet``.
        period: seconds between refreshes.
    """

    def __init__(
        self,
        planner: Callable[[], Any],
        time_limit: float,
        enabled: bool = True,
        period: float = 0.2,
    ) -> None:
        self.planner, self.time_limit, self.period = planner, time_limit, period
        self.enabled = enabled and sys.stderr.isatty()
        self._done = threading.Event()
        self._thread: threading.Thread | None = None

    def __enter__(self) -> Progress:
        if self.enabled:
            self._thread = threading.Thread(target=self._run, name="hpp-irrt-progress", daemon=True)
            self._thread.start()
        return self

    def __exit__(self, *exc_info: Any) -> None:
        self._done.set()
        if self._thread is not None:
            self._thread.join()

    def _run(self) -> None:
        from tqdm import tqdm

        start = time.perf_counter()
        with tqdm(
            total=self.time_limit,
            file=sys.stderr,
            leave=False,
            bar_format="planning {bar} {n:.1f}/{total:.0f} s  {desc}",
        ) as bar:
            finished = None
            while not self._done.wait(self.period):
                planner = self.planner()
                stats = None if planner is None else planner.stats
                now = time.perf_counter() - start
                if stats is None:
                    bar.n = min(now, self.time_limit)
                    bar.refresh()
                    continue
                text = f"iterations {stats.iterations}  nodes {stats.nodes}"
                if stats.termination:  # the planner is done: the path is being shortened
                    finished = now if finished is None else finished
                    text += f"  ({stats.termination}; shortening the path {now - finished:.1f} s)"
                else:
                    bar.n = min(now, self.time_limit)
                bar.set_description_str(text, refresh=False)
                bar.refresh()
