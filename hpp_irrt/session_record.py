"""Session records now live in :mod:`hpp_irrt.records` (one record of a run or a session).

The names this module had are kept, as re-exports.
"""

from __future__ import annotations

from .records import (
    FORMAT_VERSION,
    SessionRecord,
    SessionRecordError,
    problem_fingerprint,
    tree_digest,
)

__all__ = [
    "FORMAT_VERSION",
    "SessionRecord",
    "SessionRecordError",
    "problem_fingerprint",
    "tree_digest",
]
