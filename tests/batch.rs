//! The batched kernel (`Model::run_batch`, [`BATCH`] realisations in SIMD lanes) against the scalar
//! kernel (`Model::run`), which is the independent reference here: each lane must reproduce, bit
//! for bit, every output series, the statistics, the final state and the errors of its own scalar
//! run, whatever the other lanes do (lose contact or not, diverge, pad a short batch).
//!
//! The comparisons are of the bits (`f64::to_bits`), not to a tolerance: the batch performs each
//! lane's scalar operations in the scalar order (docs/model.md, "Batched stepping"), so any
//! difference at all is a bug (or a change of the scalar path's arithmetic that the batch has not
//! followed).

use wheelrail::batch::{BatchWorkspace, BATCH};
use wheelrail::contact::Contact;
use wheelrail::error::Error;
use wheelrail::integrate::{RunOptions, Series, Workspace, SERIES};
use wheelrail::model::{Model, Operating, Wheel};
use wheelrail::statistics::{Statistics, Windowed};
use wheelrail::track::{Realisation, TrackModel};
use wheelrail::wheel::WheelModes;

const DT: f64 = 2e-6;
/// 20 ms: long enough for the corrugation to build up a loss of contact, short enough for a debug
/// build.
const SAMPLES: usize = 10_001;
const SETTLE: usize = 1_000;

fn model(real: Realisation, wheel: Wheel, op: Operating) -> Model {
    Model::new(&TrackModel::paper(real), &wheel, &Contact::default(), &op).unwrap()
}

/// Corrugation-like roughness: a 1 kHz sine of amplitude `amp` faded in over 2 ms, plus a weaker
/// broadband part whose phases depend on `seed` (so lanes of one amplitude still differ).
fn roughness(amp: f64, seed: u64) -> Vec<f64> {
    let tau = 2.0 * std::f64::consts::PI;
    (0..SAMPLES)
        .map(|i| {
            let t = i as f64 * DT;
            let fade = (t / 2e-3).min(1.0);
            let broad: f64 = (1..40)
                .map(|k| {
                    let f = 100.0 * k as f64;
                    let ph = 0.7 * (k * k) as f64 + seed as f64;
                    0.1 * amp / k as f64 * (tau * f * t + ph).sin()
                })
                .sum();
            fade * (amp * (tau * 1000.0 * t).sin() + broad)
        })
        .collect()
}

fn same_bits(what: &str, a: &[f64], b: &[f64]) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    if let Some(i) = (0..a.len()).find(|&i| a[i].to_bits() != b[i].to_bits()) {
        panic!("{what}: sample {i}: batch {:e} vs scalar {:e}", a[i], b[i]);
    }
}

/// Every series of `a` and `b`, bit for bit.
fn same_series(what: &str, a: &Series, b: &Series) {
    for (k, name) in SERIES.iter().enumerate() {
        same_bits(&format!("{what} {name}"), a.row(k), b.row(k));
    }
    assert_eq!(a.in_contact, b.in_contact, "{what} in_contact");
}

fn same_summary(what: &str, a: &Statistics, b: &Statistics) {
    let (a, b) = (a.summary(), b.summary());
    let bits = |s: &wheelrail::statistics::Summary| {
        [
            s.peak_vertical_force,
            s.min_vertical_force,
            s.mean_vertical_force,
            s.rms_vertical_force,
            s.peak_lateral_force,
            s.rms_lateral_force,
            s.contact_loss_fraction,
            s.wheel_lateral_drift,
        ]
        .map(f64::to_bits)
    };
    assert_eq!(bits(&a), bits(&b), "{what}: {a:?} vs {b:?}");
    assert_eq!(
        (a.contact_loss_events, a.samples),
        (b.contact_loss_events, b.samples),
        "{what}"
    );
}

type Obs = Windowed<Series>;

fn observer(n: usize) -> Obs {
    Windowed {
        start: SETTLE,
        stats: Statistics::new(0.0),
        inner: Series::with_len(n),
    }
}

/// What the scalar kernel gives for one realisation: the run's result, its observer and final
/// state.
fn scalar(m: &Model, r: &[f64], opts: &RunOptions) -> (wheelrail::Result<()>, Obs, Vec<f64>) {
    let mut ws = Workspace::new(m);
    let mut obs = observer(r.len());
    obs.stats = Statistics::new(m.parts().3.load);
    let res = m.run(r, DT, opts, &mut ws, &mut obs);
    (res, obs, ws.state().to_vec())
}

/// Run `lanes` as one batch and compare each lane with its scalar run; returns the lanes'
/// results.
fn check_batch(what: &str, m: &Model, lanes: &[Vec<f64>], opts: &RunOptions) -> Vec<bool> {
    let refs: Vec<&[f64]> = lanes.iter().map(|r| r.as_slice()).collect();
    let mut ws = BatchWorkspace::new(m);
    let load = m.parts().3.load;
    let mut obs: [Obs; BATCH] = std::array::from_fn(|_| {
        let mut o = observer(lanes[0].len());
        o.stats = Statistics::new(load);
        o
    });
    let out = m.run_batch(&refs, DT, opts, &mut ws, &mut obs).unwrap();
    assert_eq!(out.len(), lanes.len());
    let mut ok = Vec::new();
    for (l, r) in lanes.iter().enumerate() {
        let what = format!("{what}, lane {l}");
        let (res, sobs, state) = scalar(m, r, opts);
        match (&out[l], &res) {
            (Ok(()), Ok(())) => {
                same_series(&what, &obs[l].inner, &sobs.inner);
                same_summary(&what, &obs[l].stats, &sobs.stats);
                // The final state bit for bit, but for the sign of zero: the modal form's padding
                // lanes (no input, no output) hold +-0 in the scalar kernel, which steps them,
                // and 0 in the batch, which skips them.
                let (a, b) = (ws.state(l), state);
                let fold = |v: &[f64]| -> Vec<f64> {
                    v.iter().map(|x| if *x == 0.0 { 0.0 } else { *x }).collect()
                };
                same_bits(&format!("{what} final state"), &fold(&a), &fold(&b));
                ok.push(true);
            }
            (Err(a), Err(b)) => {
                assert_eq!(a.to_string(), b.to_string(), "{what}");
                if let (
                    Error::Diverged {
                        time: ta, step: sa, ..
                    },
                    Error::Diverged {
                        time: tb, step: sb, ..
                    },
                ) = (a, b)
                {
                    assert_eq!((ta.to_bits(), sa), (tb.to_bits(), sb), "{what}");
                }
                // Up to the failure, the lane saw what the scalar observer saw.
                same_series(&what, &obs[l].inner, &sobs.inner);
                ok.push(false);
            }
            (a, b) => panic!("{what}: batch {a:?}, scalar {b:?}"),
        }
    }
    // Lanes beyond the batch were never observed.
    for o in &obs[lanes.len()..] {
        assert_eq!(o.stats.summary().samples, 0);
    }
    ok
}

fn contact_lost(m: &Model, r: &[f64]) -> bool {
    let (res, obs, _) = scalar(m, r, &RunOptions::default());
    res.is_ok() && obs.inner.in_contact.iter().any(|c| !c)
}

#[test]
fn lanes_reproduce_the_scalar_kernel_on_the_paper_cases() {
    // The paper's four cases (offset 10 and 30 mm, load 50 and 100 kN), vertical + lateral and
    // vertical only; in each batch some lanes stay in contact and some lose it, in each half of
    // the eight lanes (checked below, so the masked contact law is exercised lane by lane, and
    // in both registers of the AVX2 pair).
    let amps = [2e-6, 150e-6, 8e-6, 300e-6, 200e-6, 1e-6, 100e-6, 5e-6];
    assert_eq!(amps.len(), BATCH);
    let lanes: Vec<Vec<f64>> = amps
        .iter()
        .enumerate()
        .map(|(l, a)| roughness(*a, l as u64))
        .collect();
    for lateral in [true, false] {
        for offset in [0.010, 0.030] {
            for load in [50e3, 100e3] {
                let op = Operating {
                    offset,
                    load,
                    lateral,
                    ..Operating::default()
                };
                let m = model(Realisation::Modal, Wheel::default(), op);
                let lost: Vec<bool> = lanes.iter().map(|r| contact_lost(&m, r)).collect();
                for half in lost.chunks(4) {
                    assert!(
                        half.iter().any(|x| *x) && half.iter().any(|x| !*x),
                        "loss of contact in some lanes only: {lost:?} (offset {offset}, load {load})"
                    );
                }
                // Every back end: portable, AVX2, and AVX-512 where the CPU has it (else AVX2
                // again).
                for (portable_simd, avx512) in [(true, false), (false, false), (false, true)] {
                    let opts = RunOptions {
                        portable_simd,
                        avx512,
                        ..RunOptions::default()
                    };
                    let what = format!(
                        "lateral {lateral}, offset {offset}, load {load}, portable {portable_simd}, avx512 {avx512}"
                    );
                    let ok = check_batch(&what, &m, &lanes, &opts);
                    assert!(ok.iter().all(|x| *x), "{what}: {ok:?}");
                }
            }
        }
    }
}

#[test]
fn a_diverging_lane_fails_alone() {
    // A runaway limit of 1.6 W: the strongly corrugated lanes exceed it (each at its own step),
    // the mild ones finish, bit for bit as on their own; a short batch (3 lanes) is padded.
    let m = model(Realisation::Modal, Wheel::default(), Operating::default());
    let opts = RunOptions {
        runaway_factor: 1.6,
        ..RunOptions::default()
    };
    let lanes = vec![roughness(1e-6, 0), roughness(80e-6, 1), roughness(3e-6, 2)];
    let ok = check_batch("runaway", &m, &lanes, &opts);
    assert_eq!(ok, [true, false, true]);
    // Two lanes fail at different steps, one is invalid input, one completes.
    let mut bad = roughness(1e-6, 3);
    bad[17] = f64::NAN;
    let lanes = vec![
        roughness(80e-6, 4),
        roughness(2e-6, 5),
        bad.clone(),
        roughness(100e-6, 6),
    ];
    let ok = check_batch("runaway and invalid", &m, &lanes, &opts);
    assert_eq!(ok, [false, true, false, false]);
    // The same in the upper half of the eight lanes (the second register of the AVX2 pair).
    let lanes = vec![
        roughness(1e-6, 0),
        roughness(3e-6, 2),
        roughness(1e-6, 7),
        roughness(80e-6, 4),
        roughness(2e-6, 5),
        bad,
        roughness(100e-6, 6),
    ];
    let ok = check_batch("runaway and invalid, upper lanes", &m, &lanes, &opts);
    assert_eq!(ok, [true, true, true, false, true, false, false]);
}

#[test]
fn a_lane_on_the_edge_of_the_small_mass_limit_matches() {
    // dt = 20 us puts the small-mass mode (c dt / m > 1) on the guard's exact test at every
    // sample in contact: the lanes take the scalar guard's decision, sample by sample.
    let m = model(Realisation::Modal, Wheel::default(), Operating::default());
    let opts = RunOptions {
        check_step: false,
        ..RunOptions::default()
    };
    let lanes = [roughness(1e-6, 0), roughness(60e-6, 1)];
    let n = lanes[0].len();
    let mut ws = BatchWorkspace::new(&m);
    let mut obs: [Obs; BATCH] = std::array::from_fn(|_| observer(n));
    let refs: Vec<&[f64]> = lanes.iter().map(|r| r.as_slice()).collect();
    let out = m.run_batch(&refs, 20e-6, &opts, &mut ws, &mut obs).unwrap();
    for (l, r) in lanes.iter().enumerate() {
        let mut sws = Workspace::new(&m);
        let mut sobs = observer(n);
        let res = m.run(r, 20e-6, &opts, &mut sws, &mut sobs);
        assert_eq!(
            out[l].as_ref().map_err(|e| e.to_string()),
            res.as_ref().map_err(|e| e.to_string()),
            "lane {l}"
        );
        same_series(&format!("dt 20 us, lane {l}"), &obs[l].inner, &sobs.inner);
    }
}

/// A deterministic set of `n` wheel modes, 400 Hz - 9 kHz (benches/kernel.rs's).
fn wheel_modes(n: usize) -> WheelModes {
    let frac = |i: usize, k: f64| ((i as f64 * k).sin() * 43758.5453).fract().abs();
    WheelModes {
        frequencies: (0..n)
            .map(|i| 400.0 * (9000.0f64 / 400.0).powf(i as f64 / (n - 1) as f64))
            .collect(),
        damping: (0..n).map(|i| 1e-4 + 2e-3 * frac(i, 1.1)).collect(),
        modal_mass: (0..n).map(|i| 20.0 + 180.0 * frac(i, 2.3)).collect(),
        vertical: (0..n).map(|i| 2.0 * frac(i, 3.7) - 1.0).collect(),
        lateral: (0..n).map(|i| 2.0 * frac(i, 5.3) - 1.0).collect(),
    }
}

#[test]
fn flexible_wheel_and_companion_track_run_lane_by_lane() {
    // Neither has a batched loop: each lane runs the scalar kernel, with the same results.
    let lanes = vec![roughness(2e-6, 0), roughness(60e-6, 1)];
    let flex = Wheel {
        modes: wheel_modes(12),
        ..Wheel::default()
    };
    let m = model(Realisation::Modal, flex, Operating::default());
    check_batch("flexible wheel", &m, &lanes, &RunOptions::default());
    let m = model(
        Realisation::Companion,
        Wheel::default(),
        Operating::default(),
    );
    check_batch("companion", &m, &lanes, &RunOptions::default());
}

#[test]
fn bad_batches_are_refused_by_name() {
    let m = model(Realisation::Modal, Wheel::default(), Operating::default());
    let mut ws = BatchWorkspace::new(&m);
    let mut obs: [Obs; BATCH] = std::array::from_fn(|_| observer(10));
    let r = vec![0.0; 10];
    let short = vec![0.0; 9];
    let opts = RunOptions::default();
    let err = |lanes: &[&[f64]], dt: f64, ws: &mut BatchWorkspace, obs: &mut [Obs; BATCH]| {
        m.run_batch(lanes, dt, &opts, ws, obs)
            .unwrap_err()
            .to_string()
    };
    let holds = format!("roughness: a batch holds 1 to {BATCH} realisations");
    assert!(err(&[], DT, &mut ws, &mut obs).starts_with(&holds));
    let too_many: Vec<&[f64]> = vec![&r; BATCH + 1];
    assert!(err(&too_many, DT, &mut ws, &mut obs).starts_with(&holds));
    assert!(err(&[&r, &short], DT, &mut ws, &mut obs).starts_with("roughness: the realisations"));
    assert!(err(&[&r], -1.0, &mut ws, &mut obs).starts_with("dt:"));
    let other = model(
        Realisation::Companion,
        Wheel::default(),
        Operating::default(),
    );
    let mut wrong = BatchWorkspace::new(&other);
    assert!(err(&[&r], DT, &mut wrong, &mut obs).starts_with("workspace:"));
    // A roughness too short for a step is that lane's error.
    let one = vec![0.0; 1];
    let out = m.run_batch(&[&one], DT, &opts, &mut ws, &mut obs).unwrap();
    let e = out[0].as_ref().unwrap_err().to_string();
    assert!(e.starts_with("roughness: needs at least 2 samples"), "{e}");
}

#[test]
fn lanes_reproduce_the_scalar_kernel_with_a_saturating_creep_force() {
    // The creep force saturated at mu f_v (Contact::friction): the lanes run the same saturation
    // (one function, ContactLaw::creep_lanes) as the scalar loop, so bit for bit again, with
    // lanes that saturate, lose contact or do neither (checked on the scalar runs below).
    let amps = [2e-6, 150e-6, 8e-6, 300e-6, 200e-6, 1e-6, 100e-6, 5e-6];
    let lanes: Vec<Vec<f64>> = amps
        .iter()
        .enumerate()
        .map(|(l, a)| roughness(*a, l as u64))
        .collect();
    let contact = Contact {
        friction: Some(0.3),
        ..Contact::default()
    };
    for offset in [0.010, 0.030] {
        let op = Operating {
            offset,
            ..Operating::default()
        };
        let m = Model::new(
            &TrackModel::paper(Realisation::Modal),
            &Wheel::default(),
            &contact,
            &op,
        )
        .unwrap();
        // Some lane saturates (|f'_l| at mu f_v to 1 %), and some lane never comes near it.
        let near = |r: &[f64]| {
            let (res, obs, _) = scalar(&m, r, &RunOptions::default());
            assert!(res.is_ok());
            let s = &obs.inner;
            s.lateral_force_wheel()
                .iter()
                .zip(s.vertical_force())
                .filter(|(_, v)| **v > 1e3)
                .map(|(f, v)| f.abs() / (0.3 * v))
                .fold(0.0, f64::max)
        };
        let peaks: Vec<f64> = lanes.iter().map(|r| near(r)).collect();
        assert!(
            peaks.iter().any(|p| *p > 0.99),
            "offset {offset}: {peaks:?}"
        );
        assert!(peaks.iter().any(|p| *p < 0.5), "offset {offset}: {peaks:?}");
        for (portable_simd, avx512) in [(true, false), (false, false), (false, true)] {
            let opts = RunOptions {
                portable_simd,
                avx512,
                ..RunOptions::default()
            };
            let what = format!("friction 0.3, offset {offset}, portable {portable_simd}");
            let ok = check_batch(&what, &m, &lanes, &opts);
            assert!(ok.iter().all(|x| *x), "{what}: {ok:?}");
        }
    }
}
