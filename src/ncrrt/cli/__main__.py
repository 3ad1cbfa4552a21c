"""``python -m ncrrt.cli``: the ``ncrrt`` command."""

import sys

from . import main

sys.exit(main())
