"""``--wheel-modes FILE.csv`` and ``--wheel-rotation`` on ``simulate``, ``ensemble`` and
``reproduce``: the modes reach the model (the contact point moves apart from the rigid body by
the modes' static deflection, which the test computes from the CSV), and a bad file is an exit
code 2 with a message."""

from __future__ import annotations

import json

import numpy as np

import wheelrail as wr
from wheelrail import cli

MODES = wr.WheelModes(
    frequencies=[1300.0, 2100.0, 2900.0],
    damping=[0.02, 0.02, 0.02],
    modal_mass=[80.0, 50.0, 60.0],
    vertical=[1.0, 0.08, 0.7],
    lateral=[0.1, 1.0, 0.6],
    nodal_diameters=[0, 2, 3],
)


def static_deflection(modes, load=100e3):
    """sum_n phi_vn q_n with q_n = -phi_vn W / (m_n w_n^2) (docs/model.md)."""
    w = 2 * np.pi * modes.frequencies
    return float(np.sum(-(modes.vertical**2) * load / (modes.modal_mass * w**2)))


def test_simulate_takes_wheel_modes(tmp_path, capsys):
    csv = tmp_path / "modes.csv"
    MODES.to_csv(csv)
    for extra in ([], ["--wheel-rotation"]):
        out = tmp_path / "run.npz"
        argv = ["simulate", "--duration", "0.004", "--dt", "4e-6", "--wheel-modes", str(csv)]
        assert cli.main([*argv, *extra, "--out", str(out)]) == 0, capsys.readouterr().err
        with np.load(out) as z:
            dx = z["wheel_contact_vertical"][0] - z["wheel_vertical"][0]
        # rotation splits each mode into two of twice the modal mass: the same static deflection
        assert np.isclose(dx, static_deflection(MODES), rtol=1e-9)
    assert cli.main(["simulate", "--wheel-modes", str(tmp_path / "missing.csv")]) == 2
    assert "missing.csv" in capsys.readouterr().err


def test_ensemble_and_reproduce_take_wheel_modes(tmp_path, capsys):
    csv = tmp_path / "modes.csv"
    MODES.to_csv(csv)
    out = tmp_path / "ens"
    argv = ["ensemble", "-n", "2", "--duration", "0.01", "--settle", "0.002", "--quiet"]
    assert cli.main([*argv, "--out", str(out), "--wheel-modes", str(csv)]) == 0
    rigid = tmp_path / "ens_rigid"
    assert cli.main([*argv, "--out", str(rigid)]) == 0
    with np.load(out / "ensemble.npz") as a, np.load(rigid / "ensemble.npz") as b:
        assert not np.array_equal(a["rms_vertical_force"], b["rms_vertical_force"])
    rep = tmp_path / "rep"
    argv = ["reproduce", "--out", str(rep), "--duration", "0.02", "--settle", "0.005"]
    assert cli.main([*argv, "--no-figures", "--quiet", "--wheel-modes", str(csv)]) == 0
    summary = json.loads((rep / "summary.json").read_text())
    assert summary["parameters"]["wheel_modes"] == 3
    capsys.readouterr()
