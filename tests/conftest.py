"""Test configuration: with ``--import-mode=importlib`` the tests folder is not on sys.path, so
the shared measurement helpers (``tests/multisine.py``) are put there explicitly."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def small_discrete_track():
    """The small discrete track shared by the discrete-track, state-space, linear and
    moving-wheel tests: 21 bays with 4 graded end bays each side and 8 elements per bay (376
    DOFs). Its receptances are cheap; its eigen-solves (``modes``, ``state_space_modes``) are
    cached on the object, so each is solved once per session (per xdist worker) whichever file
    asks first. Read-only: a test that needs a fresh cache builds its own track."""
    from wheelrail.track.discrete import DiscreteTrack

    return DiscreteTrack(n_bays=21, end_bays=4, elements_per_bay=8)


@pytest.fixture(scope="session")
def moving_track(small_discrete_track):
    """The track of the moving-wheel tests (tests/track/test_moving.py,
    tests/studies/test_moving_ensemble.py): the small discrete track with its ~290 causal modes
    to the moving wheel's fmax solved."""
    from wheelrail.track.moving import MOVING_FMAX

    small_discrete_track.state_space_modes(fmax=MOVING_FMAX)
    return small_discrete_track
