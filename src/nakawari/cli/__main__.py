"""``python -m nakawari.cli``: the same as the ``nakawari`` console script."""

import sys

from . import main

sys.exit(main())
