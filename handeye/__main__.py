"""``python -m handeye``: see :mod:`handeye.cli`."""

import sys

from .cli import main

sys.exit(main())
