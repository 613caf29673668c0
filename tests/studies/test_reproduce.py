"""Tests of wheelrail.studies.reproduction: the paper's cases, and findings a-i computed from the
data.

The findings are checked by doctoring: a result (or a spectrum) is replaced by one built to make
the finding PASS or FAIL, and the verdict must follow the data.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from wheelrail import InputError, SimulationResult
from wheelrail.studies import findings
from wheelrail.studies import reproduction as rp

DT = 4e-6  # coarser than the paper's 2 us: keeps CI fast, still stable (limit 8.6 us)
DURATION = 0.06  # 0.05 s after settling: 20 Hz lines, bands from 100 Hz


@pytest.fixture(scope="module")
def cases():
    roughness, results = rp.run_cases(seed=1, dt=DT, duration=DURATION)
    return roughness, results


@pytest.fixture(scope="module")
def spectra(cases):
    _, results = cases
    return {k: rp.band_spectra(r) for k, r in results.items()}


def _by_key(findings):
    return {f.key: f for f in findings}


def _doctor(results, key, **series):
    out = dict(results)
    out[key] = dataclasses.replace(results[key], **series)
    return out


def test_cases_share_one_roughness_and_match_the_paper(cases):
    roughness, results = cases
    assert [c.key for c in rp.CASES] == list(results)
    for case in rp.CASES:
        r = results[case.key]
        assert isinstance(r, SimulationResult)
        np.testing.assert_array_equal(r.roughness, roughness)  # the same series for all cases
        assert (r.offset, r.load, r.lateral) == (case.offset, case.load, case.lateral)
    from wheelrail.paper import CASES as PAPER

    assert [(c.offset, c.load, c.lateral) for c in rp.CASES] == list(PAPER)


def test_every_finding_is_evaluated(cases, spectra):
    _, results = cases
    findings = rp.evaluate_findings(results, spectra=spectra)
    assert [f.key for f in findings] == list("abcdefghi")
    for f in findings:
        assert isinstance(f.passed, bool)
        assert f.verdict in ("PASS", "FAIL")
        assert f.measured and f.paper and f.definition
        json.dumps(f.to_dict())  # JSON-ready, no numpy scalars
    # without precomputed spectra the same verdicts come out
    again = rp.evaluate_findings(results)
    assert [f.verdict for f in again] == [f.verdict for f in findings]


def test_finding_a_follows_the_lateral_peaks(cases, spectra):
    _, res = cases

    def with_ratio(k):
        out = dict(res)
        for key in ("d10_w100", "d30_w100"):
            r = res[key]
            out[key] = dataclasses.replace(r, lateral_force=k * (r.vertical_force - r.load))
        return out

    low = _by_key(rp.evaluate_findings(with_ratio(0.1), spectra=spectra))["a"]
    high = _by_key(rp.evaluate_findings(with_ratio(0.5), spectra=spectra))["a"]
    assert low.passed and not high.passed
    # the reported ratio is the doctored one (settling excluded from both peaks alike)
    assert low.values["ratio_10mm"] == pytest.approx(0.1)
    assert high.values["ratio_30mm"] == pytest.approx(0.5)


@pytest.mark.parametrize(("factor", "passed"), [(3.0, True), (1.5, False)])
def test_finding_b_is_the_ratio_of_lateral_peaks(cases, spectra, factor, passed):
    _, res = cases
    doctored = _doctor(res, "d30_w100", lateral_force=factor * res["d10_w100"].lateral_force)
    b = _by_key(rp.evaluate_findings(doctored, spectra=spectra))["b"]
    assert b.passed is passed
    assert b.values["peak_ratio"] == pytest.approx(factor)


@pytest.mark.parametrize(("factor", "passed"), [(0.5, True), (1.5, False)])
def test_finding_c_compares_vertical_force_fluctuation(cases, spectra, factor, passed):
    _, res = cases
    r10 = res["d10_w100"]
    fv = r10.load + factor * (r10.vertical_force - r10.load)
    doctored = _doctor(res, "d30_w100", vertical_force=fv)
    c = _by_key(rp.evaluate_findings(doctored, spectra=spectra))["c"]
    assert c.passed is passed
    assert c.values["std_ratio"] == pytest.approx(factor)


def _contact(n, losses):
    """in_contact with `losses` separate one-sample losses after the settling time."""
    c = np.ones(n, dtype=bool)
    idx = np.linspace(int(0.5 * n), n - 2, losses).astype(int) if losses else []
    c[idx] = False
    return c


@pytest.mark.parametrize(
    ("losses_100kn", "losses_50kn", "passed"),
    [(2, 20, True), (2, 1, False), (0, 20, False)],  # 0 at 100 kN: Figure 8's loss is missing
)
def test_finding_d_counts_loss_of_contact(cases, spectra, losses_100kn, losses_50kn, passed):
    _, res = cases
    n = res["d10_w100"].time.size
    doctored = _doctor(res, "d10_w100", in_contact=_contact(n, losses_100kn))
    doctored = _doctor(doctored, "d10_w50", in_contact=_contact(n, losses_50kn))
    d = _by_key(rp.evaluate_findings(doctored, spectra=spectra))["d"]
    assert d.passed is passed
    assert d.values["events_100kN"] == losses_100kn
    assert d.values["events_50kN"] == losses_50kn


def _peaked(spec, name, centre, height=30.0):
    """A copy of a spectrum dict with series `name` flat except one band `height` dB up."""
    out = {k: np.array(v, copy=True) for k, v in spec.items()}
    out[name] = np.zeros_like(out[name]) + np.where(out["centres"] == centre, height, 0.0)
    return out


@pytest.mark.parametrize(("band", "passed"), [(1250.0, True), (1600.0, True), (800.0, False)])
def test_finding_e_locates_the_lateral_spectral_peak(cases, spectra, band, passed):
    _, res = cases
    doctored = dict(spectra)
    for key in ("d10_w100", "d30_w100"):
        s = _peaked(spectra[key], "lateral_force", band)
        doctored[key] = _peaked(s, "rail_lateral", band)
    e = _by_key(rp.evaluate_findings(res, spectra=doctored))["e"]
    assert e.passed is passed
    assert set(e.values["peak_band_hz"].values()) == {band}


@pytest.mark.parametrize(
    ("peaks", "passed"),
    [((200.0, 1000.0), True), ((250.0, 800.0), True), ((400.0, 1000.0), False), ((200.0,), False)],
)
def test_finding_f_needs_both_vertical_force_peaks(cases, spectra, peaks, passed):
    _, res = cases
    doctored = dict(spectra)
    for key in ("d10_w100", "d30_w100"):
        s = {k: np.array(v, copy=True) for k, v in spectra[key].items()}
        c = s["centres"]
        levels = -0.01 * np.arange(c.size)  # falling: its only local maximum is the first band
        assert c[0] not in (200.0, 250.0, 800.0, 1000.0)
        for p in peaks:
            levels[c == p] = 20.0
        s["vertical_force"] = levels
        doctored[key] = s
    f = _by_key(rp.evaluate_findings(res, spectra=doctored))["f"]
    assert f.passed is passed


@pytest.mark.parametrize(
    ("diffs", "passed"),
    [
        ({"10mm": (25.0, 13.0), "30mm": (17.0, 6.0)}, True),  # the paper's numbers
        ({"10mm": (25.0, 13.0), "30mm": (26.0, 6.0)}, False),  # low-frequency gap grows
        ({"10mm": (10.0, 13.0), "30mm": (8.0, 6.0)}, False),  # 10 mm: larger above 1.3 kHz
    ],
)
def test_finding_g_level_differences(cases, spectra, diffs, passed):
    _, res = cases
    doctored = dict(spectra)
    for off, key in (("10mm", "d10_w100"), ("30mm", "d30_w100")):
        s = {k: np.array(v, copy=True) for k, v in spectra[key].items()}
        low, high = diffs[off]
        s["lateral_force"] = s["vertical_force"] - np.where(s["centres"] <= 1000.0, low, high)
        doctored[key] = s
    g = _by_key(rp.evaluate_findings(res, spectra=doctored))["g"]
    assert g.passed is passed
    assert g.values["low_10mm_db"] == pytest.approx(diffs["10mm"][0])
    assert g.values["high_30mm_db"] == pytest.approx(diffs["30mm"][1])


@pytest.mark.parametrize(("gain_db", "passed"), [(12.0, True), (3.0, False)])
def test_finding_h_is_the_band_rms_ratio(cases, spectra, gain_db, passed):
    _, res = cases
    doctored = dict(spectra)
    off = {k: np.array(v, copy=True) for k, v in spectra["d30_w100"].items()}
    off["rail_lateral"] = off["rail_lateral"] + gain_db  # every band gain_db higher
    doctored["d30_w100_lateral_off"] = off
    h = _by_key(rp.evaluate_findings(res, spectra=doctored))["h"]
    assert h.passed is passed
    assert h.values["band_rms_ratio"] == pytest.approx(10 ** (gain_db / 20))


@pytest.mark.parametrize(("sign", "passed"), [(1.0, True), (-1.0, False)])
def test_finding_i_is_the_sign_of_the_wheel_drift(cases, spectra, sign, passed):
    _, res = cases
    doctored = dict(res)
    for case in rp.CASES:
        r = res[case.key]
        doctored[case.key] = dataclasses.replace(r, wheel_lateral=sign * 1e-3 * r.time)
    i = _by_key(rp.evaluate_findings(doctored, spectra=spectra))["i"]
    assert i.passed is passed
    assert all(np.sign(v) == sign for v in i.values["drift_m"].values())


def test_settling_is_excluded(cases, spectra):
    """A spike during the start-up changes no finding: statistics start at t = settle."""
    _, res = cases
    r = res["d10_w100"]
    spike = r.lateral_force.copy()
    spike[: int(0.5 * rp.DEFAULT_SETTLE / DT)] = 1e9
    before = _by_key(rp.evaluate_findings(res, spectra=spectra))
    after = _by_key(
        rp.evaluate_findings(_doctor(res, "d10_w100", lateral_force=spike), spectra=spectra)
    )
    assert after["a"].values == before["a"].values
    assert after["b"].values == before["b"].values


def test_missing_case_is_an_input_error(cases):
    _, res = cases
    partial = {k: v for k, v in res.items() if k != "d10_w50"}
    with pytest.raises(InputError, match="d10_w50"):
        rp.evaluate_findings(partial)


def test_band_spectra_of_a_short_record_start_at_a_resolvable_band(cases, spectra):
    s = spectra["d10_w100"]
    assert set(findings.SPECTRUM_SERIES) <= set(s)
    # 0.05 s record: 20 Hz lines; the 50-80 Hz bands hold no line, 100 Hz is the first
    assert s["centres"][0] == 100.0
    assert s["centres"][-1] == 5000.0
    assert all(np.all(np.isfinite(s[k])) for k in findings.SPECTRUM_SERIES)


def test_reproduce_writes_summaries_without_figures(tmp_path):
    repro = rp.reproduce(tmp_path, dt=DT, duration=0.03, figures=False)
    names = sorted(p.name for p in tmp_path.iterdir())
    assert names == sorted([f"case_{c.key}.npz" for c in rp.CASES] + ["summary.json", "summary.md"])
    data = json.loads((tmp_path / "summary.json").read_text())
    assert [f["key"] for f in data["findings"]] == list("abcdefghi")
    assert data["passed"] == sum(f.passed for f in repro.findings)
    assert data["parameters"]["seed"] == 1 and data["parameters"]["dt"] == DT
    md = (tmp_path / "summary.md").read_text()
    for f in repro.findings:  # every row, with its measured value and verdict
        assert f"| {f.key} | {f.title} |" in md
        assert f.measured in md
        assert f"**{f.verdict}**" in md
    # the npz holds what the run computed
    with np.load(tmp_path / "case_d30_w100.npz") as z:
        np.testing.assert_array_equal(z["lateral_force"], repro.results["d30_w100"].lateral_force)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [({"settle": 0.05}, "settle"), ({"fade_in": -1.0}, "fade_in"), ({"dt": 1e-4}, "dt")],
)
def test_reproduce_bad_input_names_the_parameter(tmp_path, kwargs, name):
    args = {"dt": DT, "duration": 0.03, "figures": False, **kwargs}
    with pytest.raises(InputError, match=name):
        rp.reproduce(tmp_path, **args)


def test_docs_table_is_the_registry_definitions():
    """docs/reproduce.md restates each finding's definition as the registry has it (written once,
    in the measuring function's docstring)."""
    import os

    path = os.path.join(os.path.dirname(__file__), os.pardir, os.pardir, "docs", "reproduce.md")
    if not os.path.exists(path):
        pytest.skip("docs/ is not next to the tests (not a source checkout)")
    with open(path, encoding="utf-8") as handle:
        text = handle.read()
    for f in findings.FINDINGS.values():
        row = f"| {f.key} | {f.title} | {f.definition.replace('|', chr(92) + '|')} |"
        assert row in text, row


def test_band_spectra_of_a_decimated_run_use_the_kept_sample_spacing():
    # every=2 keeps every other sample: the spectra must be read at 2 dt, not dt (which would
    # put each band an octave up).  At dt = 2 us the record sampled at 4 us still resolves
    # 5 kHz and holds nothing above its 125 kHz Nyquist frequency worth a band, so the levels
    # agree with the full run's within 0.5 dB (aliasing and the window's edge).
    import wheelrail as wr
    from wheelrail.studies.reproduction import band_spectra

    r = wr.generate(wr.CORRUGATED_140, 2e-6, 0.05, seed=1, fade_in=0.005)
    full = band_spectra(wr.simulate(r, 2e-6), settle=0.01)
    half = band_spectra(wr.simulate(r, 2e-6, every=2), settle=0.01)
    np.testing.assert_array_equal(full["centres"], half["centres"])
    np.testing.assert_allclose(half["vertical_force"], full["vertical_force"], atol=0.5)
