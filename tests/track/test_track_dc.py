"""The track model valid from 0 Hz (TrackModel.static_exact), the static-point option of the fits,
the band a track model records and the warning for excitation below it.

The reference values are computed here from Table 1 (the physical track of section 2), not from
the fit."""

import warnings

import numpy as np
import pytest
from scipy import integrate
from scipy.special import erf

import wheelrail as wr
from wheelrail import InputError, TrackModel, TransferFunction
from wheelrail.excitation.defects import dip
from wheelrail.excitation.synthesis import generate
from wheelrail.paper import TABLE1
from wheelrail.studies.reproduction import DEFAULT_FADE_IN, run_cases
from wheelrail.track.fitting import (
    fit_receptance,
    fit_static_exact,
    fit_track,
    fit_track_csv,
    static_compliances,
)
from wheelrail.track.model import BAND_ENERGY_LIMIT, band_energy_fraction
from wheelrail.track.receptance import TrackParameters, lateral_receptances, vertical_receptance

UNDAMPED = TrackParameters().replace(eta_r=1e-9, eta_p=1e-9, eta_b=1e-9)


def _foundation_stiffness():
    """s, N/m^2: Table 1's pad and ballast stiffnesses are per unit rail length (N/m^2, the
    sleeper mass 270 kg/m too), so in series they give the Winkler modulus directly."""
    return TABLE1["k_pv"] * TABLE1["k_bv"] / (TABLE1["k_pv"] + TABLE1["k_bv"])


def _euler_static():
    """Static point compliance of an infinite Euler beam on a Winkler foundation,
    1 / (8 EI beta^3), beta = (s / 4 EI)^(1/4) (Hetenyi, Beams on Elastic Foundation, 1946)."""
    EI = TABLE1["E"] * TABLE1["I"]
    beta = (_foundation_stiffness() / (4.0 * EI)) ** 0.25
    return 1.0 / (8.0 * EI * beta**3)


def _timoshenko_static():
    """The same for the Timoshenko rail of section 2 (shear deformation adds compliance), by
    quadrature of the static wavenumber integral w(0) = (1/pi) int_0^inf W(k) dk with
    W(k) = (EI k^2 + kGA) / (EI kGA k^4 + s EI k^2 + s kGA) (the eq. of vertical_receptance's
    Notes at omega = 0)."""
    EI = TABLE1["E"] * TABLE1["I"]
    kGA = TABLE1["kappa"] * TABLE1["G"] * TABLE1["A"]
    s = _foundation_stiffness()

    def W(k):
        return (EI * k**2 + kGA) / (EI * kGA * k**4 + s * EI * k**2 + s * kGA)

    beta = (s / (4.0 * EI)) ** 0.25
    value, _ = integrate.quad(W, 0.0, np.inf, epsabs=0.0, epsrel=1e-10, limit=200, points=None)
    assert beta > 0.0
    return value / np.pi


def test_independent_static_references_agree_with_the_physical_receptance():
    # the references above against the residue evaluation of section 2 with the damping taken
    # to zero at 1 mHz: they are the same quantity to rounding (1e-6 is far above both errors)
    euler = complex(vertical_receptance(1e-3, UNDAMPED, beam="euler-bernoulli")).real
    timo = complex(vertical_receptance(1e-3, UNDAMPED)).real
    assert euler == pytest.approx(_euler_static(), rel=1e-6)
    assert timo == pytest.approx(_timoshenko_static(), rel=1e-6)
    assert static_compliances()[0] == pytest.approx(timo, rel=1e-9)


def test_static_vertical_compliance_is_the_physical_tracks():
    static = _timoshenko_static()  # 9.53e-9 m/N
    new = TrackModel.static_exact().vertical.dc_gain
    # within 3 %: the brief's tolerance; the DC point is imposed, so it is met to rounding
    assert new == pytest.approx(static, rel=0.03)
    assert new == pytest.approx(static, rel=1e-6)
    # Table 2's fit, made over 50-5000 Hz, is 12 % softer at 0 Hz: the reason for the new model
    assert TrackModel.paper().vertical.dc_gain / static == pytest.approx(1.116, abs=0.005)
    # and the Euler beam would be 6.3 % stiffer than the Timoshenko rail: not the reference
    assert _euler_static() / static == pytest.approx(0.937, abs=0.002)


def test_static_lateral_block_is_the_physical_tracks():
    # the multiple-beam model's f -> 0 values (undamped), computed here at 0.1 mHz
    ll, lt, tt = (complex(x).real for x in lateral_receptances(1e-4, UNDAMPED))
    track = TrackModel.static_exact()
    # imposed exactly; 1e-6 covers the f -> 0 evaluation (the mass terms are ~1e-12 at 0.1 mHz)
    assert track.lateral.dc_gain == pytest.approx(ll, rel=1e-6)
    assert track.cross.dc_gain == pytest.approx(lt, rel=1e-6)
    assert track.torsional.dc_gain == pytest.approx(tt, rel=1e-6)
    # Table 2's lateral is 24 % softer at 0 Hz
    assert TrackModel.paper().lateral.dc_gain / ll == pytest.approx(1.238, abs=0.005)


def _db(tf, f, H):
    return 20.0 * np.log10(np.abs(tf.freqresp(f) / H))


def test_vertical_receptance_within_1_db_rms_of_the_physical_track():
    f = np.geomspace(50.0, 5000.0, 997)  # not the fit's 400 points
    H = vertical_receptance(f)
    new = _db(TrackModel.static_exact().vertical, f, H)
    old = _db(TrackModel.paper().vertical, f, H)
    rms = np.sqrt(np.mean(new**2))
    # 1 dB rms: the brief's bar (it is 0.62 dB; Table 2 has 0.77 dB and 2.6 dB at most)
    assert rms < 1.0
    assert rms <= np.sqrt(np.mean(old**2))
    assert np.max(np.abs(new)) <= np.max(np.abs(old))


def test_lateral_block_as_close_to_the_physical_track_as_table_2():
    f = np.geomspace(50.0, 5000.0, 311)
    physical = lateral_receptances(f)
    new = TrackModel.static_exact()
    old = TrackModel.paper()
    for name, H in zip(("lateral", "cross", "torsional"), physical):
        d_new = _db(getattr(new, name), f, H)
        d_old = _db(getattr(old, name), f, H)
        # rms within Table 2's (0.52, 0.67, 0.26 dB; the new fits give 0.23, 0.40, 0.14 dB)
        assert np.sqrt(np.mean(d_new**2)) <= np.sqrt(np.mean(d_old**2)), name
        assert np.max(np.abs(d_new)) <= np.max(np.abs(d_old)), name


def test_low_frequency_is_a_stiffness_with_viscous_damping():
    track = TrackModel.static_exact()
    f = np.geomspace(1e-3, 50.0, 400)
    for tf in (track.vertical, track.lateral, track.torsional):
        H = tf.freqresp(f)
        # passive (exp(i omega t): a compliance with damping has Im H < 0) all the way down
        assert np.all(H.imag < 0.0), tf.name
        # viscous: the phase goes to 0 linearly in f (within 1 % between 1 and 10 mHz), where
        # the hysteretic physical receptance keeps a constant phase (-29 deg vertical)
        ratio = tf.freqresp(0.01).imag / tf.freqresp(0.001).imag
        assert ratio == pytest.approx(10.0, rel=0.01), tf.name
        assert abs(np.degrees(np.angle(tf.freqresp(1e-3)))) < 0.01, tf.name
    phys = vertical_receptance(1e-3)
    assert np.degrees(np.angle(phys)) == pytest.approx(-28.8, abs=0.2)


def test_static_exact_runs_like_the_paper_model():
    # every pole stable (checked on construction) and no stiffer: the RK4 limit stays the paper's
    new = wr.stable_time_step(track=TrackModel.static_exact())
    assert new == pytest.approx(wr.stable_time_step(), rel=0.01)
    assert TrackModel.static_exact(realisation="companion").realisation == "companion"


def test_shipped_coefficients_are_the_recipes():
    fitted = fit_static_exact()
    shipped = TrackModel.static_exact()
    f = np.concatenate(([1e-3, 1.0, 10.0], np.geomspace(50.0, 5000.0, 200)))
    for a, b in zip(fitted.transfer_functions(), shipped.transfer_functions()):
        assert a.order == b.order and a.b.size == b.b.size, a.name
        # the same fit to rounding (1e-6: BLAS differences between machines move the last
        # digits of a least-squares solution, not the response)
        np.testing.assert_allclose(a.freqresp(f), b.freqresp(f), rtol=1e-6, err_msg=a.name)
    assert fitted.band == shipped.band == (0.0, 5000.0)


# ----------------------------------------------------------------------------- the DC option
def test_fit_receptance_imposes_the_static_point_with_either_method():
    f = np.geomspace(50.0, 5000.0, 200)
    H = vertical_receptance(f)
    for method in ("invfreqs", "vector-fitting"):
        tf = fit_receptance(f, H, 3, 4, dc_gain=9.5e-9, method=method)
        assert tf.dc_gain == pytest.approx(9.5e-9, rel=1e-12), method
        assert tf.fit.rms_db < 1.0, method
    free = fit_receptance(f, H, 3, 4)
    assert free.dc_gain != pytest.approx(9.5e-9, rel=0.01)


def test_bad_static_points_are_refused_naming_the_parameter():
    f = np.geomspace(50.0, 5000.0, 50)
    H = vertical_receptance(f)
    for bad in (0.0, float("nan"), "x"):
        with pytest.raises(InputError) as exc:
            fit_receptance(f, H, 3, 4, dc_gain=bad)
        assert exc.value.parameter == "dc_gain"
    alphas = TrackModel.paper().freqresp(f)
    with pytest.raises(InputError) as exc:
        fit_track(f, *alphas, dc_gains=(1e-8, 1e-8))
    assert exc.value.parameter == "dc_gains"
    with pytest.raises(InputError) as exc:
        fit_track(f, *alphas, dc_gains=(1e-8, 0.0, None, None))
    assert exc.value.parameter == "dc_gains[1]"


# ------------------------------------------------------------------------------------ the band
def test_every_track_model_knows_its_band(tmp_path):
    assert TrackModel.paper().band == (50.0, 5000.0)
    assert TrackModel.static_exact().band == (0.0, 5000.0)
    assert TrackModel.paper().replace(realisation="companion").band == (50.0, 5000.0)
    f = np.geomspace(100.0, 3000.0, 120)
    alphas = TrackModel.paper().freqresp(f)
    assert fit_track(f, *alphas).band == (100.0, 3000.0)
    statics = [tf.dc_gain for tf in TrackModel.paper().transfer_functions()]
    assert fit_track(f, *alphas, dc_gains=statics).band == (0.0, 3000.0)
    assert fit_track(f, *alphas, dc_gains=[statics[0], None, None, None]).band == (100.0, 3000.0)
    path = tmp_path / "track.csv"
    TrackModel.paper().to_csv(path, f)
    assert fit_track_csv(path).band == (100.0, 3000.0)
    v, ll, lt, tt = TrackModel.paper().transfer_functions()
    assert TrackModel(v, ll, lt, tt).band is None  # built by hand: unknown
    for bad in ((10.0, 5.0), (-1.0, 10.0), (0.0, float("inf")), "band"):
        with pytest.raises(InputError) as exc:
            TrackModel(v, ll, lt, tt, band=bad)
        assert exc.value.parameter == "track.band"
    assert isinstance(v, TransferFunction)


def test_band_energy_fraction():
    t = np.arange(200000) * 5e-6  # 1 s
    low = np.sin(2 * np.pi * 20.0 * t)
    high = np.sin(2 * np.pi * 400.0 * t)
    # a quarter of the variance at 20 Hz (to the block average's 0.3 % and the window's
    # sidelobes: 1e-3)
    assert band_energy_fraction(0.5 * low + high, 5e-6, 50.0) == pytest.approx(0.2, abs=1e-3)
    assert band_energy_fraction(high, 5e-6, 50.0) < 1e-4
    assert band_energy_fraction(np.ones(1000), 5e-6, 50.0) == 0.0
    # too short to resolve 50 Hz: nothing below it
    assert band_energy_fraction(low[:4000], 5e-6, 50.0) == 0.0
    # a transient's energy spectrum: a Gaussian bump exp(-(t/tau)^2) has
    # |X(f)|^2 ~ exp(-2 (pi f tau)^2), so the fraction below f_lo is erf(sqrt(2) pi f_lo tau)
    tau = 2e-3
    bump = np.exp(-(((t - 0.01) / tau) ** 2))[:8000]  # 40 ms, shorter than 1/f_lo's resolution
    exact = erf(np.sqrt(2.0) * np.pi * 50.0 * tau)
    assert band_energy_fraction(bump, 5e-6, 50.0, transient=True) == pytest.approx(exact, abs=0.01)


def _dip_roughness(speed, dt=1e-6):
    profile = dip(1e-3, 0.5).trajectory(0.46)
    return profile.series(dt, 0.1, speed=speed, start=0.01, repeat=False)


def test_a_dip_at_40_km_h_warns_on_table_2_and_not_on_the_0_hz_model():
    v = 40 / 3.6  # a 0.5 m dip at 11 m/s: 22 Hz, far below Table 2's 50 Hz
    r = _dip_roughness(v)
    assert band_energy_fraction(r, 1e-6, 50.0) > 0.5
    with pytest.warns(UserWarning, match=r"of its variance below 50 Hz.*50-5000 Hz") as record:
        wr.simulate(r, 1e-6, speed=v, track=TrackModel.paper(), outputs=["vertical_force"])
    assert len(record) == 1 and "static_exact" in str(record[0].message)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        wr.simulate(r, 1e-6, speed=v, track=TrackModel.static_exact(), outputs=["vertical_force"])
    # simulate()'s default stays Table 2 (the paper's model): it warns too
    with pytest.warns(UserWarning, match="below 50 Hz"):
        wr.simulate(r, 1e-6, speed=v, outputs=["vertical_force"])


def test_impact_study_defaults_to_the_0_hz_model_and_warns_once_on_table_2():
    defect = dip(1e-3, 0.5)
    speeds = [40 / 3.6, 80 / 3.6]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        study = wr.impact_study(defect, speeds, dt=2e-6, tail=0.01)
    assert study.simulate_options["track"].band == (0.0, 5000.0)
    with pytest.warns(UserWarning) as record:
        wr.impact_study(defect, speeds, dt=2e-6, tail=0.01, track=TrackModel.paper())
    messages = [str(w.message) for w in record if issubclass(w.category, UserWarning)]
    assert len(messages) == 1  # one for the study, not one per speed
    assert "trajectory puts" in messages[0] and "50-5000 Hz" in messages[0]
    assert "2 of 2 speeds" in messages[0]


def test_the_paper_cases_do_not_warn():
    # CORRUGATED_140 has no band below 50 Hz: the records' resolved energy there is ~1e-5,
    # against the 1 % limit
    for seed in (1, 2, 3):
        r = generate(wr.CORRUGATED_140, 2e-6, 0.11, speed=wr.paper.SPEED, seed=seed,
                     fade_in=DEFAULT_FADE_IN)  # fmt: skip
        assert band_energy_fraction(r, 2e-6, 50.0) < 0.01 * BAND_ENERGY_LIMIT
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        run_cases(dt=2e-6, duration=0.11)
        run_cases(dt=4e-6, duration=0.03, seed=6)
