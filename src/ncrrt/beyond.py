"""The old name of `ncrrt.beyond_paper` (reproduce's "beyond the paper" section), kept
for one release."""

import warnings

from .beyond_paper import *  # noqa: F403
from .beyond_paper import __all__  # noqa: F401

warnings.warn("ncrrt.beyond is now ncrrt.beyond_paper", DeprecationWarning, stacklevel=2)
