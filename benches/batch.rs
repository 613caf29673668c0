//! The batched kernel (`Model::run_batch`: BATCH = 8 realisations in SIMD lanes) against the scalar
//! kernel (`Model::run`), interleaved, on the paper case (Figure 8: W = 100 kN, delta = 10 mm,
//! 0.11 s at dt = 2 us = 55,000 RK4 steps), statistics only (what an ensemble's step loop does).
//!
//! Each repeat runs BATCH scalar realisations and one batch of the same BATCH roughness series,
//! one after the other, and times each by the CPU time of this thread
//! (`CLOCK_THREAD_CPUTIME_ID`), which other processes on a shared machine change far less than
//! the wall time. Prints min / median / max of ns per step per realisation and the ratio.
//!
//! Then the same for whole ensemble realisations (synthesis, stepping with statistics and the
//! band windows, Hann band analysis; `benches/ensemble.rs`'s configuration): BATCH
//! `Ensemble::run_one` (scalar kernel) against one `Ensemble::run_lanes` (batched), ms per
//! realisation.
//!
//! Run: `cargo bench --bench batch [-- REPEATS]` (default 15).

mod common;

use common::{ensemble_config, paper_model, roughness, DT, LINES, SAMPLES};
use std::hint::black_box;
use wheelrail::batch::{BatchWorkspace, BATCH};
use wheelrail::ensemble::Ensemble;
use wheelrail::integrate::{Observer, RunOptions, Workspace};
use wheelrail::model::{Model, Sample, Wheel};
use wheelrail::statistics::Statistics;
use wheelrail::track::Realisation;

#[repr(C)]
struct Timespec {
    sec: i64,
    nsec: i64,
}

extern "C" {
    fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
}

/// This thread's CPU time, ns: `clock_gettime(CLOCK_THREAD_CPUTIME_ID)` (Linux x86-64/aarch64;
/// /proc/thread-self/schedstat is only brought up to date at scheduler ticks).
fn thread_ns() -> f64 {
    const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
    let mut t = Timespec { sec: 0, nsec: 0 };
    // SAFETY: `t` is a valid, writable timespec (two 64-bit fields on 64-bit Linux).
    let rc = unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut t) };
    assert_eq!(rc, 0, "clock_gettime");
    t.sec as f64 * 1e9 + t.nsec as f64
}

/// The statistics an ensemble keeps (peak, mean, rms ... of f_v, f_l, y_w).
struct Stats(Statistics);

impl Observer for Stats {
    #[inline(always)]
    fn observe(&mut self, _i: usize, s: &Sample) {
        self.0.push(s.fv, s.fl, s.yw);
    }
}

fn summary(label: &str, v: &mut [f64], unit: &str) -> f64 {
    v.sort_by(f64::total_cmp);
    let med = v[v.len() / 2];
    println!(
        "{label:<34} min {:7.2}  median {:7.2}  max {:7.2} {unit}",
        v[0],
        med,
        v[v.len() - 1]
    );
    med
}

fn ratio_line(r: &mut [f64]) {
    r.sort_by(f64::total_cmp);
    println!(
        "{:<34} min {:7.2}  median {:7.2}  max {:7.2} x (scalar / batched, per repeat)",
        "speed-up",
        r[0],
        r[r.len() / 2],
        r[r.len() - 1]
    );
}

/// Four whole ensemble realisations, scalar (run_one) and batched (run_lanes), interleaved.
fn realisations(model: &Model, repeats: usize) {
    // benches/ensemble.rs's paper case: CORRUGATED_140-like lines up to 5.6 kHz, bands
    // 50 Hz - 200 kHz, statistics from 10 ms.
    let cfg = ensemble_config();
    let ens = Ensemble::new(model.clone(), cfg).expect("ensemble");
    let phases: Vec<Vec<f64>> = (0..BATCH)
        .map(|l| {
            (0..LINES)
                .map(|k| 3.0 * (0.77 * k as f64 + l as f64).sin())
                .collect()
        })
        .collect();
    let rows: Vec<&[f64]> = phases.iter().map(|v| v.as_slice()).collect();
    let mut ws = ens.workspace().expect("workspace");
    let (mut scalar, mut batch, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for rep in 0..=repeats {
        let t0 = thread_ns();
        for r in &rows {
            black_box(ens.run_one(r, &mut ws).expect("scalar").summary);
        }
        let t1 = thread_ns();
        let out = ens.run_lanes(&rows, &mut ws);
        assert!(out.iter().all(|o| o.is_ok()));
        black_box(out);
        let t2 = thread_ns();
        if rep > 0 {
            scalar.push((t1 - t0) / 4e6);
            batch.push((t2 - t1) / 4e6);
            ratio.push((t1 - t0) / (t2 - t1));
        }
    }
    println!("whole ensemble realisations (synthesis, stepping, Hann bands), thread CPU time");
    summary("scalar Ensemble::run_one", &mut scalar, "ms/realisation");
    summary("batched Ensemble::run_lanes", &mut batch, "ms/realisation");
    ratio_line(&mut ratio);
}

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(15);
    let model = paper_model(Realisation::Modal, &Wheel::default());
    let opts = RunOptions {
        check_step: false,
        ..RunOptions::default()
    };
    let lanes: Vec<Vec<f64>> = (0..BATCH).map(|l| roughness(SAMPLES, DT, 37 * l)).collect();
    let refs: Vec<&[f64]> = lanes.iter().map(|r| r.as_slice()).collect();
    let mut ws = Workspace::new(&model);
    let mut bws = BatchWorkspace::new(&model);
    let per = ((SAMPLES - 1) * BATCH) as f64;
    let (mut scalar, mut batch, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for rep in 0..=repeats {
        let t0 = thread_ns();
        for r in &lanes {
            let mut o = Stats(Statistics::new(0.0));
            model
                .run(r, DT, &opts, &mut ws, &mut o)
                .expect("scalar run");
            black_box(o.0.summary());
        }
        let t1 = thread_ns();
        let mut o: [Stats; BATCH] = std::array::from_fn(|_| Stats(Statistics::new(0.0)));
        let out = model
            .run_batch(&refs, DT, &opts, &mut bws, &mut o)
            .expect("batch");
        assert!(out.iter().all(|r| r.is_ok()));
        black_box(o[0].0.summary());
        let t2 = thread_ns();
        if rep > 0 {
            // (repeat 0 warms the caches and the page tables up)
            scalar.push((t1 - t0) / per);
            batch.push((t2 - t1) / per);
            ratio.push((t1 - t0) / (t2 - t1));
        }
    }
    println!(
        "paper case, {} steps x {BATCH} realisations, {repeats} interleaved repeats, thread CPU time",
        SAMPLES - 1
    );
    summary("scalar Model::run", &mut scalar, "ns/step/realisation");
    summary(
        &format!("batched Model::run_batch ({BATCH} lanes)"),
        &mut batch,
        "ns/step/realisation",
    );
    ratio_line(&mut ratio);
    realisations(&model, repeats.div_ceil(3));
}
