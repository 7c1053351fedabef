"""``hpp-irrt replay``: re-run a recorded session and check that it gives the same tree."""

from __future__ import annotations

import argparse

from .common import EXIT_NOT_SOLVED, EXIT_OK, out


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "replay",
        help="replay a recorded session and check it gives the same tree",
        description="Re-run the planner on the user states a session recorded\n"
        "(`hpp-irrt interactive --record FILE`) and check that it builds the same tree.",
    )
    p.add_argument("file", help="session record (JSON) of `hpp-irrt interactive --record`")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..records import SessionRecord
    from ..session import replay

    record = SessionRecord.load(args.file)
    solution, planner, same = replay(record)
    st = solution.stats
    out(
        f"replayed {record.steps} steps of {record.planner} (seed {record.seed}) "
        f"on {record.problem['name']}: "
        f"solved {solution.solved}  nodes {st.nodes}  collision checks {st.collision_checks}"
    )
    if same:
        out("same tree as recorded: True")
        return EXIT_OK
    out(
        f"same tree as recorded: False — the replay built {st.nodes} nodes, the session "
        f"{record.nodes}; the problem and the events match the record, so the difference "
        "comes from the code that ran (another hpp-irrt, Pinocchio or Coal) or a "
        "nondeterminism in it"
    )
    return EXIT_NOT_SOLVED
