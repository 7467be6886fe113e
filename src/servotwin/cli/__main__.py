"""`python -m servotwin.cli`: the command line, as the `servotwin` script runs it."""

import sys

from .commands import main

sys.exit(main())
