//! Criterion benchmarks of the ensemble kernel's parts for the paper case (issue 7): the roughness
//! synthesis (one 100,000-point inverse real FFT, tiled to 55,001 samples), the band analysis of
//! two 50,001-sample outputs (one complex FFT), and one whole realisation (synthesis, 55,000 RK4
//! steps with streaming statistics, four band spectra).
//!
//! Run: `cargo bench --bench ensemble`. The Python-level benchmark of 1000 realisations is
//! `benches/bench_ensemble.py`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use wheelrail::batch::BATCH;
use wheelrail::contact::Contact;
use wheelrail::ensemble::{fft_length, BandAnalyser, BandPlan, Ensemble, EnsembleConfig, Window};
use wheelrail::integrate::RunOptions;
use wheelrail::model::{Model, Operating, Wheel};
use wheelrail::synth::Synthesiser;
use wheelrail::track::{Realisation, TrackModel};

const DT: f64 = 2e-6;
const PERIOD: usize = 100_000; // 5 Hz lines at 2 us
const LINES: usize = 1124; // CORRUGATED_140's lines up to 5.6 kHz
const SAMPLES: usize = 55_001;
const SETTLE: usize = 5_000;

/// Bands 50 Hz - 200 kHz: what third_octave reports for 50,001 samples at 2 us.
fn edges() -> Vec<f64> {
    (-13..=24)
        .map(|b| 1000.0 * 10f64.powf((2.0 * b as f64 - 1.0) / 20.0))
        .collect()
}

/// A smooth spectrum of ~3 um lines (no divergence) and deterministic phases.
fn lines() -> (Vec<f64>, Vec<f64>) {
    let a = (1..=LINES)
        .map(|k| {
            if k >= 10 {
                3e-6 / (k as f64).sqrt()
            } else {
                0.0
            }
        })
        .collect();
    let p = (0..LINES).map(|k| 3.0 * (0.77 * k as f64).sin()).collect();
    (a, p)
}

fn parts(c: &mut Criterion) {
    let (a, p) = lines();
    let mut g = c.benchmark_group("ensemble_paper_case");
    g.sample_size(20);
    let mut synth = Synthesiser::new(PERIOD, LINES).unwrap();
    let mut r = vec![0.0; SAMPLES];
    g.bench_function("synthesise_roughness", |b| {
        b.iter(|| synth.series(&a, &p, black_box(&mut r)).unwrap())
    });
    let mut an = BandAnalyser::new(
        // The ensemble's analysed length: the last fft_length(50,001) = 50,000 samples.
        BandPlan::new(&edges(), fft_length(SAMPLES - SETTLE), DT).unwrap(),
        Window::Hann,
    )
    .unwrap();
    let x = r[SETTLE..].to_vec();
    let y: Vec<f64> = x.iter().map(|v| 0.3 * v).collect();
    let (mut lx, mut ly) = (vec![0.0; 37], vec![0.0; 37]);
    g.bench_function("band_levels_pair", |b| {
        b.iter(|| {
            an.levels_pair(&x, &y, 1.0, 1.0, &mut lx, &mut ly).unwrap();
            black_box(lx[0] + ly[0])
        })
    });
    let model = Model::new(
        &TrackModel::paper(Realisation::Modal),
        &Wheel::default(),
        &Contact::default(),
        &Operating::default(),
    )
    .unwrap();
    let ens = Ensemble::new(
        model,
        EnsembleConfig {
            amplitudes: a.clone(),
            period: PERIOD,
            samples: SAMPLES,
            dt: DT,
            settle: SETTLE,
            band_edges: edges(),
            keep: vec![],
            window: Window::Hann,
            run: RunOptions::default(),
        },
    )
    .unwrap();
    let mut ws = ens.workspace().unwrap();
    g.bench_function("one_realisation", |b| {
        b.iter(|| black_box(ens.run_one(&p, &mut ws).unwrap().summary))
    });
    // BATCH realisations in the batched kernel (per iteration: BATCH, so divide by BATCH).
    let q: Vec<Vec<f64>> = (0..BATCH)
        .map(|l| p.iter().map(|v| v + 0.1 * l as f64).collect())
        .collect();
    let rows: Vec<&[f64]> = q.iter().map(|v| v.as_slice()).collect();
    g.bench_function("batch_of_realisations", |b| {
        b.iter(|| {
            black_box(
                ens.run_lanes(&rows, &mut ws)[BATCH - 1]
                    .as_ref()
                    .unwrap()
                    .summary,
            )
        })
    });
    g.finish();
}

criterion_group!(benches, parts);
criterion_main!(benches);
