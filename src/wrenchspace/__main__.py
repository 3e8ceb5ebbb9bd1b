"""``python -m wrenchspace``: the command line (:func:`wrenchspace.cli.main`)."""

import sys

from .cli import main

sys.exit(main())
