"""``python -m flexswing``: the same command line as the ``flexswing`` script."""

import sys

from flexswing.cli.main import main

sys.exit(main())
