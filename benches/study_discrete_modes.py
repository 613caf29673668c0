"""Study: how many causal (state-space) modes the moving wheel on the discrete track needs.

For tracks of ``--bays`` bays (graded end zones of ``end_bays``, ``end_loss_factor``) and
``--elements`` elements per bay, solves the quadratic eigenproblem once (dense, all 2n
eigenvalues; the wall time printed), then for each ``--fmax`` keeps the modes with
``|lam| <= 2 pi fmax`` and prints the number of modes (complex / real), the largest ``|lam|``
and ``|lam| dt`` at dt = 2 us, and the max / rms dB error of the modal receptance, with and
without the static residual, over 50 Hz - 5 kHz above a sleeper and at mid-span, against

* ``modal``: the direct viscous solve of the same track (the truncation error alone), and
* ``total``: the direct viscous solve of the 81-bay track with 16 elements per bay,
  which adds the track-length and element errors.

Also prints the viscous-vs-hysteretic comparison of the default track (``--compare``).

Run: ``python benches/study_discrete_modes.py [--bays 21,31,41] [--elements 8,12,16]
[--fmax 5e3,6e3,8e3,10e3,15e3] [--compare]``.  The tables of ``docs/discrete.md``
("Time-domain damping and state-space modes") are its output.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from wheelrail.track.discrete import DiscreteTrack, ViscousDamping

F = np.geomspace(50.0, 5000.0, 200)
POSITIONS = (0.0, 0.5)
DT = 2e-6

#: end zones of the shorter tracks (bays, extra loss factor at the rail end)
END_ZONES = {21: (6, 0.6), 31: (8, 0.6), 41: (10, 0.3), 61: (10, 0.3), 81: (10, 0.3)}


def db(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return 20.0 * np.log10(np.abs(a) / np.abs(b))


def stats(e: np.ndarray) -> str:
    return f"{np.abs(e).max():.2f}/{np.sqrt(np.mean(e**2)):.2f}"


def compare() -> None:
    print("viscous vs hysteretic, default track, max/rms dB (50-500 Hz, 0.5-2 kHz, 2-5 kHz, all)")
    bands = ((50, 500), (500, 2000), (2000, 5000), (50, 5000))
    for name, vd in (
        ("defaults", ViscousDamping()),
        ("pad at 550 Hz, rail at 1060 Hz", ViscousDamping(pad=549.6, rail=1060.3)),
    ):
        t = DiscreteTrack(damping=vd)
        for x in POSITIONS:
            e = db(t.viscous_receptance(F, position=x), t.vertical_receptance(F, position=x))
            cells = [stats(e[(F >= a) & (F <= b)]) for a, b in bands]
            print(f"  {name:32s} x={x:.1f}  " + "  ".join(cells), flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bays", default="21,31,41")
    ap.add_argument("--elements", default="8,12,16")
    ap.add_argument("--fmax", default="5e3,6e3,8e3,10e3,15e3")
    ap.add_argument("--compare", action="store_true")
    ap.add_argument("--end-frequency", type=float, default=None, help="end-zone reference, Hz")
    args = ap.parse_args()
    if args.compare:
        compare()
    bays = [int(b) for b in args.bays.split(",")]
    elements = [int(e) for e in args.elements.split(",")]
    fmaxes = [float(f) for f in args.fmax.split(",")]
    ref_track = DiscreteTrack()
    ref = {x: ref_track.viscous_receptance(F, position=x) for x in POSITIONS}
    print(
        "bays end el/bay DOFs eig_s | fmax modes(real) max|lam|dt | "
        "modal max/rms: no residual, residual | total max/rms: no residual, residual | "
        "total with residual below 2 kHz"
    )
    for nb in bays:
        eb, el = END_ZONES[nb]
        for ne in elements:
            t = DiscreteTrack(
                n_bays=nb,
                elements_per_bay=ne,
                end_bays=eb,
                end_loss_factor=el,
                damping=ViscousDamping(end=args.end_frequency),
            )
            n = t.mass_matrix().shape[0]
            direct = {x: t.viscous_receptance(F, position=x) for x in POSITIONS}
            t0 = time.perf_counter()
            t.state_space_modes(fmax=fmaxes[0])
            eig = time.perf_counter() - t0
            for fm in fmaxes:
                ss = t.state_space_modes(fmax=fm)
                cells = []
                for against in (direct, ref):
                    for res in (False, True):
                        e = np.concatenate(
                            [
                                db(ss.receptance(F, position=x, residual=res), against[x])
                                for x in POSITIONS
                            ]
                        )
                        cells.append(stats(e))
                low = np.concatenate([F <= 2000.0] * len(POSITIONS))
                e = np.concatenate([db(ss.receptance(F, position=x), ref[x]) for x in POSITIONS])
                cells.append(stats(e[low]))
                n_real = int(np.sum(ss.weight != 2.0))
                print(
                    f"{nb:4d} {eb:2d}/{el:.1f} {ne:3d} {n:5d} {eig:6.1f} | {fm / 1e3:4.0f}k "
                    f"{ss.n_modes:5d}({n_real:3d}) {ss.max_abs_lam * DT:.3f} | "
                    f"{cells[0]:>10s} {cells[1]:>10s} | {cells[2]:>10s} {cells[3]:>10s}"
                    f" | <2k {cells[4]:>10s}",
                    flush=True,
                )


if __name__ == "__main__":
    main()
