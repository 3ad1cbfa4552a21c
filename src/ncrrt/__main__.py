"""``python -m ncrrt``: the ``ncrrt`` command (as the installed script runs it).

The installed ``ncrrt`` script puts its signal handlers in place before anything heavy
is imported; under ``python -m ncrrt`` the package's own imports (numpy, numba) run
first, so a signal in that first second ends Python with its own message instead.
"""

import sys

from _ncrrt_entry import main

sys.exit(main())
