"""tests/core: make the helper modules (core_compare, core_strategies) importable.

The suite runs with --import-mode=importlib, which does not put test directories on sys.path;
the helpers carry a ``core_`` prefix so they cannot shadow another area's modules.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
