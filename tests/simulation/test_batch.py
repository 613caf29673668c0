"""The batched kernel from Python (``_core.batch_statistics``: rows run ``_core.BATCH`` at a time
in SIMD lanes) against the scalar kernel (``_core.simulate`` with statistics only) on the same
roughness: the statistics must be identical (the batch performs each lane's scalar arithmetic in
the scalar order, docs/model.md "Batched stepping"), and an ensemble of realisations that lose
contact or diverge must equal the scalar ``simulate()`` of each."""

from __future__ import annotations

import numpy as np
import pytest

from wheelrail import Contact, InputError, SimulationError, TrackModel, _core
from wheelrail.excitation.roughness import CORRUGATED_140
from wheelrail.excitation.synthesis import generate
from wheelrail.simulation._kernel import kernel_args
from wheelrail.studies.montecarlo import STATISTICS, ensemble

DT = 2e-6
DURATION = 0.02
SETTLE = 2500


def model(**kw):
    args = {"load": 100e3, "offset": 0.010, "speed": 140 / 3.6, "lateral": True}
    args.update(kw)
    layout, _ = kernel_args(
        args["load"],
        args["offset"],
        args["speed"],
        args["lateral"],
        kw.get("track"),
        None,
        kw.get("contact"),
    )
    return layout


def rows(n, scale):
    return np.stack(
        [scale[i % len(scale)] * generate(CORRUGATED_140, DT, DURATION, seed=i) for i in range(n)]
    )


@pytest.mark.parametrize("offset, load", [(0.010, 100e3), (0.030, 50e3)])
def test_batch_statistics_equal_the_scalar_kernel(offset, load):
    # A full batch and a padded one (BATCH + 3 rows); amplitudes from gentle to contact-losing;
    # on the default path (AVX-512 where the CPU has it) and on the AVX2 one.
    assert _core.BATCH == 8
    n = _core.BATCH + 3
    m = model(offset=offset, load=load)
    r = rows(n, [1.0, 6.0, 0.5, 4.0])
    out = _core.batch_statistics(r, DT, model=m, settle=SETTLE)
    assert _core.batch_statistics(r, DT, model=m, settle=SETTLE, avx512=False) == out
    assert len(out) == n
    lost = 0
    for i, row in enumerate(r):
        ref = _core.simulate(row, DT, model=m, outputs=[], settle=SETTLE)["statistics"]
        assert out[i] == ref, i  # exact: same bits (dict of floats compared with ==)
        lost += ref["contact_loss_fraction"] > 0
    assert 0 < lost < n  # some rows lose contact, some do not


def test_lane_by_lane_batches_equal_the_scalar_kernel():
    # A companion-form track runs the batch's rows one after the other through the scalar kernel,
    # each seen as one lane of the batch's observer: every row's statistics must still be its own
    # scalar run's (the other lanes' accumulators untouched by its samples).
    m = model(track=TrackModel.paper("companion"))
    r = rows(_core.BATCH + 2, [1.0, 6.0, 0.5])
    out = _core.batch_statistics(r, DT, model=m, settle=SETTLE)
    for i, row in enumerate(r):
        ref = _core.simulate(row, DT, model=m, outputs=[], settle=SETTLE)["statistics"]
        assert out[i] == ref, i  # exact: same bits
    assert len({o["peak_vertical_force"] for o in out}) == len(out)  # the rows differ


def test_a_failed_row_is_its_own_error():
    m = model(contact=Contact(small_mass=0.4))
    r = rows(4, [0.2, 12.0])
    r[2, 7] = np.nan
    out = _core.batch_statistics(r, DT, model=m, settle=SETTLE)
    assert isinstance(out[2], InputError) and str(out[2]).startswith("roughness: must be finite")
    for i in (0, 1, 3):
        try:
            ref = _core.simulate(r[i], DT, model=m, outputs=[], settle=SETTLE)["statistics"]
        except SimulationError as e:
            assert isinstance(out[i], SimulationError), i
            assert str(out[i]) == str(e) and out[i].step == e.step and out[i].time == e.time
        else:
            assert out[i] == ref, i
    assert any(isinstance(o, SimulationError) for o in out)
    assert any(isinstance(o, dict) for o in out)


def test_bad_batches_are_refused_by_name():
    m = model()
    with pytest.raises(InputError, match="^dt: "):
        _core.batch_statistics(np.zeros((2, 10)), -1.0, model=m)
    with pytest.raises(InputError, match="^roughness: needs at least 2 samples"):
        _core.batch_statistics(np.zeros((2, 0)), DT, model=m)
    out = _core.batch_statistics(np.zeros((1, 1)), DT, model=m)
    assert isinstance(out[0], InputError)


def test_ensemble_realisations_are_their_scalar_simulations():
    # The ensemble runs eight realisations per batch (12: a full batch and a short one, on two
    # threads): each completed realisation's statistics
    # equal those of simulate() on its roughness (ens.simulate(i)), exactly; with a 0.4 kg small
    # mass some realisations of seed 1 diverge (tests/studies/test_ensemble.py's FRAGILE case),
    # and their errors are simulate()'s.
    kw = {"duration": DURATION, "settle": SETTLE * DT, "progress": False, "seed": 1}
    with pytest.warns(RuntimeWarning, match=r"^ensemble: \d+ of 12 realisations failed"):
        ens = ensemble(12, workers=2, contact=Contact(small_mass=0.4), **kw)
    assert 0 < ens.ok.sum() < 12
    for i in range(12):
        if ens.ok[i]:
            stats = ens.simulate(i).statistics
            for name in STATISTICS:
                assert getattr(ens, name)[i] == stats[name], (i, name)
        else:
            with pytest.raises(SimulationError) as e:
                ens.simulate(i)
            failed = next(f for f in ens.failed if f.index == i)
            assert str(e.value) in str(failed.error) or str(failed.error) in str(e.value)
