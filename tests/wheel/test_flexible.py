"""``wheelrail reproduce --wheel flexible``: the paper's cases with the flexible wheel beside the
rigid one."""

from __future__ import annotations

import numpy as np
import pytest

import wheelrail as wr
from wheelrail.cli import build_parser
from wheelrail.studies.reproduction import CASES
from wheelrail.studies.wheel_comparison import COMPARED_SERIES, compare_wheels

SHORT = dict(duration=0.04, settle=0.01, cases=CASES[:2])  # two cases, 0.03 s analysed


def _compare(**kwargs):
    return compare_wheels(**SHORT, **kwargs)


def test_cli_has_the_wheel_option():
    args = build_parser().parse_args(["reproduce", "--out", "x", "--wheel", "flexible"])
    assert args.wheel == "flexible"
    assert build_parser().parse_args(["reproduce", "--out", "x"]).wheel == "rigid"
    with pytest.raises(SystemExit):
        build_parser().parse_args(["reproduce", "--out", "x", "--wheel", "soft"])


def test_modes_of_enormous_modal_mass_change_nothing():
    # The limit m_n -> infinity removes the modes from the receptance (eq. in docs/wheel.md):
    # the flexible wheel must then give the rigid wheel's spectra.  1e9 kg against the 595 kg
    # wheel: the modal terms are 1e-7 of the mass term, far below 0.01 dB.
    heavy = wr.WheelModes(
        frequencies=[370.0, 1750.0], damping=[1e-4, 1e-4], modal_mass=[1e9, 1e9],
        vertical=[0.1, 1.0], lateral=[1.0, 0.2], nodal_diameters=[2, 2],
    )  # fmt: skip
    comparison = _compare(modes=heavy)
    for series in COMPARED_SERIES:
        for key, change in comparison.band_change(series).items():
            np.testing.assert_allclose(change, 0.0, atol=0.01, err_msg=f"{series}, {key}")


def test_wheel_920_comparison_reports_every_case():
    comparison = _compare()
    assert len(comparison.modes) == len(wr.wheel_920())
    text = comparison.summary()
    for case in SHORT["cases"]:
        assert case.label in text
        for series in COMPARED_SERIES:
            assert np.all(np.isfinite(comparison.flexible[case.key][series]))


def test_lateral_force_off_is_reported_as_zero_not_nan(tmp_path):
    # The Figure 12 case has f_l = 0 with either wheel: its f_l change is undefined (None, and
    # "(f_l = 0)" in the table), never NaN; the figure of all cases draws.
    pytest.importorskip("matplotlib")
    from wheelrail.plot.wheel import comparison_figure

    cmp = compare_wheels(duration=0.03, settle=0.01, cases=(CASES[0], CASES[3]))
    off = CASES[3].key
    assert cmp.overall_change("lateral_force")[off] is None
    assert np.all(cmp.band_change("lateral_force")[off] == 0.0)
    assert isinstance(cmp.overall_change("rail_lateral")[off], float)
    assert "nan" not in cmp.summary() and "(f_l = 0)" in cmp.summary()
    path = comparison_figure(str(tmp_path), cmp)
    assert (tmp_path / "wheel_flexible_spectra.png").stat().st_size > 10_000, path
