//! The batched kernel (`Model::run_batch`: four realisations in SIMD lanes) against the scalar
//! kernel (`Model::run`), interleaved, on the paper case (Figure 8: W = 100 kN, delta = 10 mm,
//! 0.11 s at dt = 2 us = 55,000 RK4 steps), statistics only (what an ensemble's step loop does).
//!
//! Each repeat runs four scalar realisations and one batch of the same four roughness series,
//! one after the other, and times each by the CPU time of this thread
//! (`/proc/thread-self/schedstat`), which other processes on a shared machine change far less
//! than the wall time. Prints min / median / max of ns per step per realisation and the ratio.
//!
//! Run: `cargo bench --bench batch [-- REPEATS]` (default 15).

use std::hint::black_box;
use wheelrail::batch::{BatchWorkspace, BATCH};
use wheelrail::contact::Contact;
use wheelrail::integrate::{Observer, RunOptions, Workspace};
use wheelrail::model::{Model, Operating, Sample, Wheel};
use wheelrail::statistics::Statistics;
use wheelrail::track::{Realisation, TrackModel};

const DT: f64 = 2e-6;
const SAMPLES: usize = 55_001;

/// This thread's CPU time, ns (Linux: the scheduler's run time of the thread).
fn thread_ns() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").expect("schedstat (Linux)");
    s.split_whitespace()
        .next()
        .and_then(|v| v.parse::<f64>().ok())
        .expect("run time")
}

/// A deterministic broadband roughness of a few micrometres (benches/kernel.rs's), shifted by
/// `shift` samples so that the four lanes differ.
fn roughness(shift: usize) -> Vec<f64> {
    (shift..SAMPLES + shift)
        .map(|i| {
            let t = i as f64 * DT;
            (1..200)
                .map(|k| {
                    let f = 50.0 + 25.0 * k as f64;
                    let phase = 1.3 * (k * k) as f64;
                    3e-6 / (k as f64).sqrt() * (2.0 * std::f64::consts::PI * f * t + phase).sin()
                })
                .sum()
        })
        .collect()
}

/// The statistics an ensemble keeps (peak, mean, rms ... of f_v, f_l, y_w).
struct Stats(Statistics);

impl Observer for Stats {
    #[inline(always)]
    fn observe(&mut self, _i: usize, s: &Sample) {
        self.0.push(s.fv, s.fl, s.yw);
    }
}

fn summary(label: &str, v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let med = v[v.len() / 2];
    println!(
        "{label:<34} min {:7.1}  median {:7.1}  max {:7.1} ns/step/realisation",
        v[0],
        med,
        v[v.len() - 1]
    );
    med
}

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(15);
    let model = Model::new(
        &TrackModel::paper(Realisation::Modal),
        &Wheel::default(),
        &Contact::default(),
        &Operating::default(),
    )
    .expect("paper model");
    let opts = RunOptions {
        check_step: false,
        ..RunOptions::default()
    };
    let lanes: Vec<Vec<f64>> = (0..BATCH).map(|l| roughness(37 * l)).collect();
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
    summary("scalar Model::run", &mut scalar);
    summary("batched Model::run_batch (4 lanes)", &mut batch);
    ratio.sort_by(f64::total_cmp);
    println!(
        "{:<34} min {:7.2}  median {:7.2}  max {:7.2} x (scalar / batched, per repeat)",
        "speed-up",
        ratio[0],
        ratio[ratio.len() / 2],
        ratio[ratio.len() - 1]
    );
}
