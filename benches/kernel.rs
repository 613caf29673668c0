//! Criterion benchmarks of the kernel: the paper case (Figure 8: W = 100 kN, delta = 10 mm,
//! 0.11 s at dt = 2 us = 55,000 RK4 steps) for both realisations, with every series recorded
//! (what `simulate()` does) and with a statistics-only observer (what an ensemble does).
//!
//! Run: `cargo bench --bench kernel`. Target (issue 2): <= 10 ms per run on one core (~180 ns
//! per step).

mod common;

use common::{paper_model, roughness};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use wheelrail::batch::{BatchWorkspace, BATCH};
use wheelrail::integrate::{Observer, RunOptions, Workspace};
use wheelrail::model::{Sample, Wheel};
use wheelrail::track::Realisation;
use wheelrail::wheel::WheelModes;

struct PeakForce(f64);

impl Observer for PeakForce {
    fn observe(&mut self, _i: usize, s: &Sample) {
        self.0 = self.0.max(s.fv);
    }
}

fn paper_case(c: &mut Criterion) {
    let dt = 2e-6;
    let n = 55_001;
    let r = roughness(n, dt, 0);
    let mut g = c.benchmark_group("paper_case_0.11s");
    g.throughput(Throughput::Elements((n - 1) as u64));
    g.sample_size(30);
    for real in [Realisation::Modal, Realisation::Companion] {
        let model = paper_model(real, &Wheel::default());
        g.bench_function(format!("{real:?}/series"), |b| {
            b.iter(|| black_box(model.simulate(&r, dt, &RunOptions::default()).unwrap()))
        });
        let mut ws = Workspace::new(&model);
        let opts = RunOptions {
            check_step: false,
            ..RunOptions::default()
        };
        g.bench_function(format!("{real:?}/stats_only"), |b| {
            b.iter(|| {
                let mut o = PeakForce(0.0);
                model.run(&r, dt, &opts, &mut ws, &mut o).unwrap();
                black_box(o.0)
            })
        });
    }
    let model = paper_model(Realisation::Modal, &Wheel::default());
    g.bench_function("stability_check", |b| {
        b.iter(|| black_box(wheelrail::integrate::stability_limit(&model).unwrap()))
    });
    g.finish();
}

/// A deterministic set of `n` wheel modes, 400 Hz - 9 kHz, each with a vertical and a lateral
/// component at the contact (the kind of set benches/bench_wheel_modes.py uses).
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

/// The paper case with the rigid wheel and with 40 wheel modes (issue 13: <= 2x).
fn flexible_wheel(c: &mut Criterion) {
    let dt = 2e-6;
    let n = 55_001;
    let r = roughness(n, dt, 0);
    let mut g = c.benchmark_group("paper_case_0.11s_wheel");
    g.throughput(Throughput::Elements((n - 1) as u64));
    g.sample_size(20);
    for modes in [0, 40] {
        let wheel = Wheel {
            modes: if modes == 0 {
                WheelModes::default()
            } else {
                wheel_modes(modes)
            },
            ..Wheel::default()
        };
        let model = paper_model(Realisation::Modal, &wheel);
        let mut ws = Workspace::new(&model);
        let opts = RunOptions {
            check_step: false,
            ..RunOptions::default()
        };
        g.bench_function(format!("{modes}_modes/stats_only"), |b| {
            b.iter(|| {
                let mut o = PeakForce(0.0);
                model.run(&r, dt, &opts, &mut ws, &mut o).unwrap();
                black_box(o.0)
            })
        });
    }
    g.finish();
}

/// The batched kernel (BATCH = 8 realisations in SIMD lanes, `Model::run_batch`) against BATCH
/// scalar runs of the same roughness, statistics only; the throughput is per realisation-step, so
/// the two lines' ns/element compare directly.
fn batched(c: &mut Criterion) {
    let dt = 2e-6;
    let n = 55_001;
    let lanes: Vec<Vec<f64>> = (0..BATCH).map(|l| roughness(n, dt, 37 * l)).collect();
    let model = paper_model(Realisation::Modal, &Wheel::default());
    let opts = RunOptions {
        check_step: false,
        ..RunOptions::default()
    };
    let mut g = c.benchmark_group("paper_case_0.11s_batch");
    g.throughput(Throughput::Elements((BATCH * (n - 1)) as u64));
    g.sample_size(20);
    let mut ws = Workspace::new(&model);
    g.bench_function("scalar_each/stats_only", |b| {
        b.iter(|| {
            let mut peak = 0.0f64;
            for r in &lanes {
                let mut o = PeakForce(0.0);
                model.run(r, dt, &opts, &mut ws, &mut o).unwrap();
                peak = peak.max(o.0);
            }
            black_box(peak)
        })
    });
    let mut bws = BatchWorkspace::new(&model);
    let refs: Vec<&[f64]> = lanes.iter().map(|r| r.as_slice()).collect();
    g.bench_function("batch/stats_only", |b| {
        b.iter(|| {
            let mut o: [PeakForce; BATCH] = std::array::from_fn(|_| PeakForce(0.0));
            let out = model.run_batch(&refs, dt, &opts, &mut bws, &mut o).unwrap();
            assert!(out.iter().all(|r| r.is_ok()));
            black_box(o.iter().map(|p| p.0).fold(0.0, f64::max))
        })
    });
    g.finish();
}

criterion_group!(benches, paper_case, flexible_wheel, batched);
criterion_main!(benches);
