"""Test configuration: with ``--import-mode=importlib`` the tests folder is not on sys.path, so
the shared measurement helpers (``tests/multisine.py``) are put there explicitly."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
