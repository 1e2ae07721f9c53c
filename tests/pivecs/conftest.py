"""Make the sibling helper module (pivecs_model.py) importable under --import-mode=importlib."""

import os
import sys

sys.path.insert(0, os.path.dirname(__file__))
