"""``python -m flexswing``: the same command line as the ``flexswing`` script."""

import sys

from .cli import main

sys.exit(main())
