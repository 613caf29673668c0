//! The saturating creep force (Contact::friction, Shen-Hedrick-Elkins) in the step loops: RK4
//! keeps its 4th order through the saturation (the law is C^2; its third derivative jumps at
//! u = 3, crossed a finite number of times), the flexible wheel and the companion track run it,
//! and the unbounded law is the default here (the paper's).

use wheelrail::contact::Contact;
use wheelrail::integrate::{RunOptions, Series};
use wheelrail::model::{Model, Operating, Wheel};
use wheelrail::track::{Realisation, TrackModel};

fn model(real: Realisation, friction: Option<f64>, op: Operating) -> Model {
    let contact = Contact {
        friction,
        ..Contact::default()
    };
    Model::new(&TrackModel::paper(real), &Wheel::default(), &contact, &op).unwrap()
}

fn run(m: &Model, r: &[f64], dt: f64) -> Series {
    m.simulate(r, dt, &RunOptions::default()).unwrap()
}

/// The largest |f| / (mu f_v) of a run over samples with f_v > 1 kN, f the creep force f'_l
/// and the spring's f_l.
fn utilisation(s: &Series, mu: f64) -> f64 {
    [s.lateral_force_wheel(), s.lateral_force()]
        .iter()
        .flat_map(|f| f.iter().zip(s.vertical_force()))
        .filter(|(_, v)| **v > 1e3)
        .map(|(f, v)| f.abs() / (mu * v))
        .fold(0.0, f64::max)
}

#[test]
fn rk4_keeps_its_fourth_order_through_the_saturation() {
    // As kernel.rs's order test (a roughness linear in time: the half-step interpolation is
    // exact), with a friction coefficient small enough that the creep force saturates during
    // the run (a numerical test of the law's smoothness, not a physical value of mu):
    // successive differences of runs at h, h/2, h/4 must still fall ~16x.
    let mu = 5e-4;
    let op = Operating {
        offset: 0.03,
        ..Operating::default()
    };
    let m = model(Realisation::Modal, Some(mu), op.clone());
    let t_end: f64 = 2e-3;
    let mut peak = 0.0;
    let mut changed = 0.0;
    let outs: Vec<f64> = [8e-6f64, 4e-6, 2e-6, 1e-6]
        .iter()
        .map(|&h| {
            let n = (t_end / h).round() as usize + 1;
            let r: Vec<f64> = (0..n).map(|i| -5e-3 * i as f64 * h).collect();
            let s = run(&m, &r, h);
            peak = utilisation(&s, mu);
            let lin = run(&model(Realisation::Modal, None, op.clone()), &r, h);
            changed = (s.lateral_force()[n - 1] - lin.lateral_force()[n - 1]).abs()
                / lin.lateral_force()[n - 1].abs();
            s.lateral_force()[n - 1] + s.vertical_force()[n - 1]
        })
        .collect();
    // The run saturates (|f_l| or |f'_l| reaches mu f_v: u >= 3) and the saturation changes
    // the result.
    assert!(peak >= 1.0 - 1e-12, "peak |f| / (mu f_v) = {peak}");
    assert!(changed > 1e-3, "relative change of f_l {changed}");
    let d: Vec<f64> = outs.windows(2).map(|w| (w[0] - w[1]).abs()).collect();
    let ratios: Vec<f64> = d.windows(2).map(|w| w[0] / w[1]).collect();
    println!("peak |f| / (mu f_v) {peak}, differences {d:?}, ratios {ratios:?}");
    for &q in &ratios {
        assert!(
            (11.0..22.0).contains(&q),
            "differences {d:?}, ratios {ratios:?}"
        );
    }
}

#[test]
fn every_loop_bounds_the_creep_force() {
    // The companion track, the modal track and a flexible wheel: |f_l|, |f'_l| <= mu f_v (to
    // rounding)
    // under a roughness strong enough to saturate (with a low mu, a wet rail's) and lose
    // contact.
    let mu = 0.02;
    let dt = 2e-6;
    let n = 20_001;
    let r: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 * dt;
            (t / 2e-3).min(1.0) * 300e-6 * (2.0 * std::f64::consts::PI * 1000.0 * t).sin()
        })
        .collect();
    let op = Operating {
        offset: 0.03,
        ..Operating::default()
    };
    let flexible = Wheel {
        modes: wheelrail::wheel::WheelModes {
            frequencies: vec![1500.0, 3200.0],
            damping: vec![1e-3, 1e-3],
            modal_mass: vec![60.0, 40.0],
            vertical: vec![0.6, 0.2],
            lateral: vec![0.4, 0.9],
        },
        ..Wheel::default()
    };
    let contact = Contact {
        friction: Some(mu),
        ..Contact::default()
    };
    for (what, real, wheel) in [
        ("companion", Realisation::Companion, Wheel::default()),
        ("modal", Realisation::Modal, Wheel::default()),
        ("flexible", Realisation::Modal, flexible),
    ] {
        let m = Model::new(&TrackModel::paper(real), &wheel, &contact, &op).unwrap();
        let s = run(&m, &r, dt);
        let u = utilisation(&s, mu);
        assert!(u > 0.99 && u <= 1.0 + 1e-12, "{what}: {u}");
        assert!(
            s.in_contact.iter().any(|c| !c),
            "{what}: no loss of contact"
        );
        // f'_l = 0 out of contact (eq. 8c).
        for (f, c) in s.lateral_force_wheel().iter().zip(&s.in_contact) {
            if !c {
                assert_eq!(*f, 0.0, "{what}");
            }
        }
    }
}
