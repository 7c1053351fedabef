"""The ``hpp-irrt`` command line: :mod:`.main` (parser, logging, errors, exit codes) and one
module per subcommand (:mod:`.plan`, :mod:`.interactive`, :mod:`.replay`, :mod:`.animate`,
:mod:`.bench`); :mod:`.common` holds what they share. Subcommand modules never import each
other.
"""

from .main import build_parser, main

__all__ = ["build_parser", "main"]
