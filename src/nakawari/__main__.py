"""``python -m nakawari``: the same as the ``nakawari`` console script."""

import sys

from .cli import main

sys.exit(main())
