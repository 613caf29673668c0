//! Criterion benchmarks of the ensemble kernel's parts for the paper case (issue 7): the roughness
//! synthesis (one 100,000-point inverse real FFT, tiled to 55,001 samples), the band analysis of
//! two 50,001-sample outputs (one complex FFT), and one whole realisation (synthesis, 55,000 RK4
//! steps with streaming statistics, four band spectra).
//!
//! Run: `cargo bench --bench ensemble`. The Python-level benchmark of 1000 realisations is
//! `benches/bench_ensemble.py`.

mod common;

use common::{
    band_edges, ensemble_config, line_amplitudes, paper_model, DT, LINES, PERIOD, SAMPLES, SETTLE,
};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use wheelrail::batch::BATCH;
use wheelrail::ensemble::{fft_length, BandAnalyser, BandPlan, Ensemble, Window};
use wheelrail::model::Wheel;
use wheelrail::synth::Synthesiser;
use wheelrail::track::Realisation;

/// The common spectrum's amplitudes and deterministic phases.
fn lines() -> (Vec<f64>, Vec<f64>) {
    let p = (0..LINES).map(|k| 3.0 * (0.77 * k as f64).sin()).collect();
    (line_amplitudes(), p)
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
        BandPlan::new(&band_edges(), fft_length(SAMPLES - SETTLE), DT).unwrap(),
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
    let model = paper_model(Realisation::Modal, &Wheel::default());
    let ens = Ensemble::new(model, ensemble_config()).unwrap();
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
