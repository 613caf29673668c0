"""The paper's findings (Wu & Thompson 2002, section 5) as the model reproduces them.

The other tests of the findings check their scoring on doctored data; this one checks the model:
the paper's four cases on the published realisation (seed 1, dt = 2 us, 0.11 s, the reference of
the README's findings table and docs/reproduce.md) must give the verdicts those pages publish.
Seven findings hold (a, c, d, f, g, h, i); b (f_l at 30 mm about three times that at 10 mm) and e
(y_r's spectrum highest at the web-bending cut-on) do not, for the reasons docs/reproduce.md
discusses. A change to the model that flips any verdict fails here.
"""

from __future__ import annotations

import pytest

from wheelrail.studies.findings import evaluate_findings
from wheelrail.studies.reproduction import run_cases

#: The verdicts of the README's findings table.
PUBLISHED = {"a": True, "b": False, "c": True, "d": True, "e": False, "f": True, "g": True,
             "h": True, "i": True}  # fmt: skip


@pytest.fixture(scope="module")
def findings():
    _, results = run_cases(seed=1)
    return {f.key: f for f in evaluate_findings(results)}


def test_the_published_verdicts_hold(findings):
    verdicts = {key: f.passed for key, f in findings.items()}
    assert verdicts == PUBLISHED, {
        k: findings[k].measured for k in verdicts if verdicts[k] != PUBLISHED[k]
    }


def test_the_published_measurements_hold(findings):
    # The README's "measured" column, to its printed precision (two digits of a ratio, one of a
    # dB level or a percentage): the published numbers are the model's, not a separate record.
    a, c, g = findings["a"].values, findings["c"].values, findings["g"].values
    assert round(a["ratio_10mm"], 2) == 0.09 and round(a["ratio_30mm"], 2) == 0.25
    assert round(c["std_ratio"], 2) == 0.71
    d = findings["d"].values
    assert (
        round(100 * d["fraction_100kN"], 2) == 0.34 and round(100 * d["fraction_50kN"], 1) == 12.9
    )
    levels = ("low_10mm_db", "high_10mm_db", "low_30mm_db", "high_30mm_db")
    assert [round(g[k], 1) for k in levels] == [25.0, 15.2, 16.8, 6.7]
    assert round(findings["h"].values["band_rms_ratio"], 1) == 4.5
    drift = findings["i"].values["drift_m"]
    assert [round(1e6 * drift[k]) for k in ("d10_w100", "d30_w100", "d10_w50")] == [411, 461, 1449]
