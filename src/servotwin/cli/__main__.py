"""`python -m servotwin.cli`: the command line, as the `servotwin` script runs it."""

import sys

from .main import main

sys.exit(main())
