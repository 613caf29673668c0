"""Test configuration: with ``--import-mode=importlib`` the tests folder is not on sys.path, so
the shared measurement helpers (``tests/multisine.py``) are put there explicitly."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def moving_track():
    """The small discrete track of the moving-wheel tests (tests/track/test_moving.py,
    tests/studies/test_moving_ensemble.py): 21 bays with 4 graded end bays and 8 elements per bay,
    ~290 causal modes to 15 kHz.  Its eigen-solve (~10 s here) is cached on the object, so
    the modes are solved once per session."""
    from wheelrail.discrete import DiscreteTrack
    from wheelrail.moving import MOVING_FMAX

    t = DiscreteTrack(n_bays=21, end_bays=4, elements_per_bay=8)
    t.state_space_modes(fmax=MOVING_FMAX)
    return t
