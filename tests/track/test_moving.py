"""The wheel moving over discrete sleepers (``simulate(track=DiscreteTrack(...))``, src/moving.rs).

References, each independent of the time stepping:

* the linear frequency-domain model (:mod:`wheelrail.analysis.linear`) with the discrete track's
modal
  receptance at a fixed contact position (:meth:`StateSpaceModes.receptance`);
* the static finite-element solution (:meth:`DiscreteTrack.static_receptance`), and a finer
  mesh for the local (clamped-element) flexibility;
* a one-degree-of-freedom quasi-static model of the wheel on the bay's varying flexibility for
  the force ripple at low speed.

The kernel alone is tested in Rust (src/moving_tests.rs: Fryba's moving-force solution, the
matrix exponential, plain RK4).
"""

from __future__ import annotations

import numpy as np
import pytest

import wheelrail as wr
from wheelrail.analysis.linear import hertz_stiffness, state_space, transfer_functions
from wheelrail.track.discrete import DiscreteTrack
from wheelrail.track.moving import MOVING_FMAX, local_flexibility

W = 100e3
M_WHEEL = 595.0


@pytest.fixture(scope="module")
def track(moving_track):
    # 21 bays with 4 graded end bays and 8 elements per bay: ~290 causal modes to 15 kHz, small
    # enough for a test (tests/conftest.py; the eigen-solve is cached on the track).
    return moving_track


def _exact_static(track, x):
    """The static deflection under a unit load at fraction x of the central bay, m/N: the FE
    nodal solution for the consistent load plus the loaded element's clamped part
    (``DiscreteTrack.static_receptance``, exact statics)."""
    return float(track.static_receptance(position=x))


def test_local_flexibility_is_the_finer_mesh():
    # The interdependent elements are exact for nodal loads: a load at mid-element of an
    # 8-element bay is at a node of a 16-element bay, where the FE static solution is exact.
    # The kernel's clamped-element polynomial (moving.local_flexibility, by Castigliano) added to
    # the coarse mesh's nodal solution must give the same deflection; and it must equal the
    # track's own interior flexibility (DiscreteTrack, by condensing the split element's
    # stiffness: an independent derivation).
    coarse = DiscreteTrack(n_bays=21, end_bays=4, elements_per_bay=8)
    fine = DiscreteTrack(n_bays=21, end_bays=4, elements_per_bay=16)
    le = coarse.spacing / 8
    q = local_flexibility(coarse.params, np.array([le]))[0]
    local = np.polynomial.polynomial.polyval(0.5, q)
    for x in (1 / 16, 5 / 16, 7 / 16):
        interior, _ = coarse._interior(float(coarse.position(x)))
        # Two closed forms of the same quantity; the polynomial is fitted through 13 exact
        # points of a degree-6 polynomial: rounding only.
        assert local == pytest.approx(interior, rel=1e-9)
        nodal = coarse.static_receptance(position=x) - interior
        want = fine.static_receptance(position=x)
        # Both exact statics of the same beam: sparse-solve rounding (~1e-12) only.
        assert nodal + local == pytest.approx(want, rel=1e-9)
        # And the local part is not negligible: ~1 % of the deflection (the kinks it removes).
        assert local > 5e-3 * want


@pytest.mark.parametrize("x", [0.0, 0.3, 0.5])
def test_static_start_is_an_equilibrium(track, x):
    # Smooth rail, contact held: the force stays W and the rail under the contact holds the
    # static deflection of the whole track (kept modes + residual + local = the exact static).
    res = wr.simulate(
        np.zeros(3001), 2e-6, track=track, position=x, moving=False, offset=0.0, settle=0.0
    )
    # Rounding of the state sums (~300 modes of ~1e-3 m each): 1e-9 of W.
    assert np.max(np.abs(res.vertical_force - W)) <= 1e-9 * W
    # The kept modes' static sum plus the residual is the FE static flexibility by construction
    # of the residual (to the solver's rounding, 1e-9), plus the local part inside an element.
    assert res.rail_vertical[0] == pytest.approx(W * _exact_static(track, x), rel=1e-8)
    assert np.ptp(res.rail_vertical) <= 1e-9 * res.rail_vertical[0]
    assert np.all(res.contact_position == pytest.approx(x * track.spacing))


class _Receptance:
    """A vertical 'transfer function' for wheelrail.analysis.linear: the discrete track's modal
    receptance at a fixed position."""

    def __init__(self, modes, position):
        self.modes, self.position = modes, position

    def freqresp(self, f):
        return self.modes.receptance(np.asarray(f, dtype=float), position=self.position)


@pytest.mark.parametrize("x", [0.0, 0.5])
@pytest.mark.parametrize("f0", [300.0, 1060.0, 2000.0])
def test_fixed_contact_is_the_linear_model(track, x, f0):
    # V = 0 at a fixed position: the small-amplitude response to a sinusoidal roughness against
    # the linear frequency-domain model (wheelrail.analysis.linear, offset and lateral coupling as
    # the
    # paper's) with H_v the discrete track's modal receptance there (kept modes + residual).
    # The start-up transient decays with the least damped mode, the pinned-pinned one (1048 Hz,
    # zeta = 0.0063 with the viscous pads referred to 1060 Hz: 42 1/s); after 0.1 s it is
    # e^-4.2 of its start, so the fit takes 0.1-0.2 s.
    dt, n, a = 2e-6, 100001, 5e-8
    t = np.arange(n) * dt
    r = a * np.sin(2 * np.pi * f0 * t)
    res = wr.simulate(r, dt, track=track, position=x, moving=False)
    sel = t >= 0.1
    basis = np.column_stack(
        [np.cos(2 * np.pi * f0 * t[sel]), np.sin(2 * np.pi * f0 * t[sel]), np.ones(sel.sum())]
    )
    c, s_, _ = np.linalg.lstsq(basis, res.vertical_force[sel], rcond=None)[0]
    got = c - 1j * s_
    paper = wr.TrackModel.paper()
    object.__setattr__(paper, "vertical", _Receptance(track.state_space_modes(fmax=MOVING_FMAX), x))
    want = transfer_functions([f0], track=paper).vertical_force[0] * (-1j * a)
    # Differences: the Hertz law's cubic term on the fundamental, (a / d0)^2 ~ 2e-7; RK4's
    # (w dt)^4 / 120 ~ 2e-9 at 2 kHz; what is left of the start-up transient after 0.1 s:
    # measured <= 9e-5 and 0.003 degrees. 5e-4 in amplitude, 0.03 degrees.
    assert abs(got) == pytest.approx(abs(want), rel=5e-4)
    assert abs(np.degrees(np.angle(got / want))) <= 0.03


@pytest.mark.slow
def test_smooth_rail_force_at_sleeper_passing_frequency(track):
    # The paper's speed and contact on a smooth rail: f_v is periodic with period L / V exactly
    # once the start-up has decayed (the track is periodic between its end zones).
    dt = 2e-6
    v = wr.paper.SPEED
    period = track.spacing / v  # 15.4 ms, 64.8 Hz
    n = int(0.1 / dt) + 1
    res = wr.simulate(np.zeros(n), dt, track=track, position=0.0)
    fv = res.vertical_force
    t = res.time
    k = int(round(period / dt))
    late = t >= 0.05
    ripple = np.ptp(fv[late])
    assert ripple > 1e3  # a real ripple: kN at this speed
    # Periodicity: f_v(t + L/V) = f_v(t). One period is not a whole number of steps (k dt is
    # within dt/2 of L/V): the shift error is |df/dt| dt/2 ~ ripple * pi dt / period ~ 4e-4 of the
    # ripple. What is left of the start-up (2.8 kN in the first period, 0.1 kN after 30 ms) and
    # the finite track (the receptance changes a little as the contact nears the end zone, 4.2
    # m on) keep it at 10-35 N, 0.2-0.6 % of the ripple, after 50 ms: 1 %.
    i = np.flatnonzero(late)[:-k]
    assert np.max(np.abs(fv[i + k] - fv[i])) <= 1e-2 * ripple
    # Zero crossings of f_v - mean (upward): one per period.
    d = fv[late] - fv[late].mean()
    up = np.flatnonzero((d[:-1] < 0) & (d[1:] >= 0))
    intervals = np.diff(t[late][up])
    # Crossing times to a step (2 us of 15.4 ms).
    assert np.mean(intervals) == pytest.approx(period, rel=2e-3)
    # Spectral peak: the largest |sum f e^(-i w t)| over 20-200 Hz lies at V / L (the search
    # grid is 0.1 Hz; the 60 ms window's main lobe is 17 Hz wide, its peak is shifted by the
    # harmonic at 2 V / L and the transient by well under 1 Hz).
    freqs = np.arange(20.0, 200.0, 0.1)
    tw = t[late]
    window = np.hanning(tw.size)
    spec = np.abs(np.exp(-2j * np.pi * freqs[:, None] * tw[None, :]) @ (window * d))
    assert freqs[np.argmax(spec)] == pytest.approx(v / track.spacing, abs=1.0)


@pytest.mark.parametrize("speed", [2.5, 5.0])
def test_quasi_static_ripple_follows_the_static_stiffness(track, speed):
    # At low speed the rail under the wheel follows the static deflection W alpha(s): its
    # difference between mid-span and above a sleeper is W (alpha(0.5) - alpha(0)) (the FE
    # static receptance at those nodes), and the force ripple is the wheel's inertia on that
    # path, f_v - W = -M_w d^2/dt^2 (W alpha(V t)).  Both are amplified by the wheel on the
    # track's static stiffness, 1 / (1 - (w / w_n)^2), w = 2 pi V / L (a 1-DOF model: the
    # wheel mass on the Hertz spring in series with the mean track flexibility).
    dt = 2e-5 if speed < 3 else 1e-5
    L = track.spacing
    n = int(4.0 * L / speed / dt) + 1
    res = wr.simulate(
        np.zeros(n), dt, track=track, position=0.0, speed=speed, lateral=False, offset=0.0
    )
    x = res.contact_position / L
    xs = np.arange(64) / 64
    alpha = np.array([_exact_static(track, xi) for xi in xs])
    w = 2 * np.pi * speed / L
    wn2 = 1.0 / (alpha.mean() + 1.0 / hertz_stiffness(W)) / M_WHEEL
    amplify = 1.0 / (1.0 - w**2 / wn2)
    # Deflection difference, bays 2 and 3 (the start-up from rest has decayed by then).
    u = res.rail_vertical
    mid = [u[np.argmin(np.abs(x - b - 0.5))] for b in (2, 3)]
    top = [u[np.argmin(np.abs(x - b))] for b in (2, 3)]
    want = W * (track.static_receptance(position=0.5) - track.static_receptance(position=0.0))
    # The nearest sample is within V dt / 2 of the node (25 um: a 1e-5 change of u); the
    # neglected track inertia, (w / w_track)^2 with the track's own resonance above 100 Hz, is
    # < 1 % at 8 Hz; the dynamic factor is itself 0.4-1.6 %. 1.5 %.
    for m_, t_ in zip(mid, top):
        assert (m_ - t_) == pytest.approx(want * amplify, rel=1.5e-2)
    # First harmonic of the force over bays 1.5-3.5 against M w^2 W |alpha_1| (alpha_1 from 64
    # positions of the exact static deflection: its quadrature error, from the cusp of alpha at
    # the sleeper, is 0.05 %).
    sel = (x >= 1.5) & (x < 3.5)
    f1 = np.mean(res.vertical_force[sel] * np.exp(-2j * np.pi * x[sel]))
    a1 = np.mean(alpha * np.exp(-2j * np.pi * xs))
    predicted = M_WHEEL * w**2 * W * abs(a1) * amplify
    # Measured 0.03 % at 5 m/s; 1 % leaves room for the track inertia and the transient.
    assert abs(f1) == pytest.approx(predicted, rel=1e-2)


def test_paper_case_on_the_discrete_track(track):
    # The paper's Figure 8 case (corrugated roughness, W = 100 kN, delta = 10 mm, 140 km/h),
    # 0.05 s on the test track: runs, keeps every output, forces of the size the continuous track
    # gives (whose severe corrugation already makes the wheel leave the rail briefly).
    dt = 2e-6
    r = wr.generate(wr.CORRUGATED_140, dt, 0.05, seed=1, fade_in=0.005)
    res = wr.simulate(r, dt, track=track)
    cont = wr.simulate(r, dt)
    assert res.vertical_force.shape == r.shape
    for name in wr.simulation.OUTPUTS:
        assert res.series(name).shape == r.shape
    assert res.contact_position[-1] == pytest.approx(wr.paper.SPEED * res.time[-1])
    assert 0.9 < res.in_contact.mean() <= 1.0
    # Same order as on the continuous track (the sleeper passing adds its ripple).
    assert 0.3 < res.rms_vertical_force / cont.rms_vertical_force < 3.0
    # A partial recording gives the same statistics as the full one (the same kernel pushes).
    part = wr.simulate(r, dt, track=track, outputs=("vertical_force",), every=10)
    assert part.peak_vertical_force == res.peak_vertical_force
    assert part.rms_vertical_force == pytest.approx(res.rms_vertical_force, rel=1e-12)


def test_paths_into_the_end_zone_and_bad_positions_are_refused(track):
    dt = 2e-6
    # 21 bays, 4 end bays: 4.2 m from the central bay to the end zone, 0.108 s at 140 km/h.
    with pytest.raises(wr.InputError) as e:
        wr.simulate(np.zeros(int(0.12 / dt)), dt, track=track)
    assert e.value.parameter == "track"
    assert "end zone" in e.value.reason and "m/s" in e.value.reason
    with pytest.raises(wr.InputError) as e:
        wr.simulate(np.zeros(100), dt, track=track, position=1.5)
    assert e.value.parameter == "position"
    with pytest.raises(wr.InputError) as e:
        wr.simulate(np.zeros(100), dt, position=0.5)  # the continuous track
    assert e.value.parameter == "position"
    with pytest.raises(wr.InputError) as e:
        wr.simulate(np.zeros(100), dt, track=track, moving="yes")
    assert e.value.parameter == "moving"


def test_other_entry_points_refuse_a_discrete_track_clearly(track):
    # The reproduction and the linear state-space model take a TrackModel: a
    # DiscreteTrack is named, with where it is taken (the ensemble takes it:
    # tests/studies/test_moving_ensemble.py; transfer_functions at a fixed position:
    # tests/track/test_linear_discrete.py).
    with pytest.raises(wr.InputError) as e:
        wr.studies.reproduction.reproduce("unused", track=track, figures=False)
    assert e.value.parameter == "track"
    assert "wheelrail.simulate()" in e.value.reason and "wheelrail.ensemble()" in e.value.reason
    with pytest.raises(wr.InputError) as e:
        state_space(track=track)
    assert e.value.parameter == "track" and "DiscreteTrack" in e.value.reason


def test_flexible_wheel_on_the_discrete_track(track):
    # The wheel's modes step beside the rail's: the static start is still an equilibrium (the
    # wheel modes hold their static deflection), and the contact point's vertical position is
    # the rail's plus the static Hertz approach.
    wheel = wr.Wheel(modes=wr.wheel_920())
    res = wr.simulate(
        np.zeros(2001), 2e-6, track=track, wheel=wheel, position=0.5, moving=False, settle=0.0
    )
    # Rounding of the rail's and the wheel's modal sums: 1e-9 of W.
    assert np.max(np.abs(res.vertical_force - W)) <= 1e-9 * W
    d0 = (W / wr.Contact().hertz_constant) ** (2 / 3)
    approach = res.wheel_contact_vertical - res.rail_vertical
    assert np.allclose(approach, d0, rtol=1e-9, atol=0)
