"""The linear model on a rail on discrete sleepers (wheelrail.analysis.linear with
track=DiscreteTrack)."""

from __future__ import annotations

import numpy as np
import pytest

import wheelrail as wr
from wheelrail.analysis.linear import state_space, transfer_functions
from wheelrail.track import TrackModel, TransferFunction
from wheelrail.track.discrete import DiscreteTrack
from wheelrail.track.receptance import lateral_receptances

F = np.geomspace(50.0, 5000.0, 40)


@pytest.fixture(scope="module")
def track(small_discrete_track):
    # 21 bays, 4 graded end bays, 8 elements per bay (tests/conftest.py: one track for the
    # session, its eigen-solves cached on it)
    assert isinstance(small_discrete_track, DiscreteTrack)
    return small_discrete_track


def test_vertical_force_is_the_closed_form_for_zero_offset(track):
    # lateral=False, delta = 0: f_v (1/k_H + H_v - 1/(M_w w^2)) = -r (docs/linear.md, L2, L3,
    # L8 with G_vv = H_v), H_v the discrete track's receptance at the position
    wheel = wr.Wheel()
    for x in (0.0, 0.5):
        tf = transfer_functions(F, offset=0.0, lateral=False, track=track, position=x)
        h_v = track.vertical_receptance(F, position=x)
        w2 = (2 * np.pi * F) ** 2
        expected = -1.0 / (1.0 / tf.hertz_stiffness + h_v - 1.0 / (wheel.vertical_mass * w2))
        np.testing.assert_allclose(tf.vertical_force, expected, rtol=1e-10)  # 8x8 solve
        np.testing.assert_allclose(tf.rail_vertical, h_v * expected, rtol=1e-10)


def test_equals_the_continuous_model_with_the_receptances_substituted(track, monkeypatch):
    # The same linear model with a TrackModel whose four transfer functions are replaced, by
    # hand, by the discrete vertical receptance at x and the continuous multiple-beam lateral,
    # cross and torsional receptances: the offset and lateral coupling paths included
    x = 0.25
    h_v = track.vertical_receptance(F, position=x)
    lat = lateral_receptances(F, track.params)
    tm = TrackModel.paper()
    table = {
        id(tm.vertical): h_v,
        id(tm.lateral): lat.alpha_ll,
        id(tm.cross): lat.alpha_lt,
        id(tm.torsional): lat.alpha_tt,
    }
    original = TransferFunction.freqresp

    def substituted(self, f):
        if id(self) in table and np.shape(f) == F.shape and np.allclose(f, F):
            return table[id(self)]
        return original(self, f)

    monkeypatch.setattr(TransferFunction, "freqresp", substituted)
    by_hand = transfer_functions(F, offset=0.02, track=tm)
    monkeypatch.undo()
    tf = transfer_functions(F, offset=0.02, track=track, position=x)
    for name in (
        "vertical_force",
        "lateral_force",
        "rail_vertical",
        "rail_lateral",
        "rail_rotation",
        "wheel_lateral",
    ):
        np.testing.assert_allclose(getattr(tf, name), getattr(by_hand, name), rtol=1e-12)
    # and the discrete track is not the paper's: the vertical force differs near the
    # pinned-pinned frequency
    paper = transfer_functions(F, offset=0.02)
    assert np.max(np.abs(np.log(np.abs(tf.vertical_force / paper.vertical_force)))) > 0.1


def test_the_force_differs_between_sleeper_and_mid_span(track):
    # at the pinned-pinned frequency the rail is much softer at mid-span, so the contact
    # force per roughness is smaller there than above a sleeper (both lateral=True)
    f = np.array([1060.0])
    mid = transfer_functions(f, track=track, position=0.5)
    above = transfer_functions(f, track=track, position=0.0)
    assert abs(mid.vertical_force[0]) < abs(above.vertical_force[0])


def test_bad_input(track):
    with pytest.raises(wr.InputError, match="^position: "):
        transfer_functions(F, track=track, position=1.5)
    with pytest.raises(wr.InputError, match="^position: "):
        transfer_functions(F, track=track, position=float("nan"))
    with pytest.raises(wr.InputError, match="^position: "):
        transfer_functions(F, position=0.5)  # TrackModel: the same everywhere
    with pytest.raises(wr.InputError, match="^track: "):
        state_space(track=track)
    with pytest.raises(wr.InputError, match="^load: "):
        transfer_functions(F, track=track, load=-1.0)
    with pytest.raises(wr.InputError, match="^f: "):
        transfer_functions([-1.0], track=track)
