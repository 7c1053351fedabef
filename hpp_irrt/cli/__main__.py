"""``python -m hpp_irrt.cli``: the ``hpp-irrt`` command."""

import sys

from .main import main

sys.exit(main())
