//! Batched stepping: [`BATCH`] realisations of one model (the same track, wheel, contact and
//! running condition, each with its own roughness) advanced together, one per SIMD lane
//! (`docs/model.md`, "Batched stepping").
//!
//! The scalar kernel ([`Model::run`]) is latency bound: the four RK4 stages of the contact and the
//! wheel form one chain of dependent operations (a square root among them) per step, while the
//! modal track's closed-form pass fills the processor's spare throughput. Here every scalar of
//! that chain (the wheel and small-mass states, the contact-point rail outputs, the Hertz law
//! with loss of contact, eq. 7, the creep damper, eq. 8 and 11-13, the wheel equations 5-6 and
//! 8d, the divergence guard) is a vector of the [`BATCH`] realisations, and the track's modal
//! states are stored per mode x [`BATCH`] lanes, so the chain's latency is paid once for four.
//!
//! Each lane performs the scalar kernel's operations in the same order (the same formulas, no
//! fused multiply-adds where the scalar path has none, the correctly rounded square root of
//! eq. 7's d^(1/2), the pass's sums reduced over the modes as the scalar `hsum4` does), so every
//! realisation gives the bits of its own scalar run: its samples, its errors (a lane that
//! diverges gets the [`Error::Diverged`] of its scalar run, with the same step, time and reason)
//! and its final state.
//!
//! Loss of contact differs per lane: the contact law is evaluated in every lane and blended with
//! zero where d <= 0 (a mask, no branch). A lane that fails, or pads a short batch, is masked out
//! of the observer; a failed lane is reset to the static equilibrium with zero roughness for the
//! rest of the run, so it stays finite and cannot slow the others (the lanes never mix).
//!
//! A companion-form track or a flexible wheel runs each realisation through the scalar kernel
//! instead (same results, no speed-up).

// Index loops in the step loop: iterator adapters and closures called from the AVX2 loop may be
// compiled without AVX2 and left out of line.
#![allow(clippy::needless_range_loop)]

use crate::error::{positive, Error, Result};
use crate::integrate::{validate_input, RunOptions, Workspace};
use crate::model::{Dynamics, Model, Sample, VM, VXW, VYW, XW, YM, YW};
use crate::observe::Observer;
use crate::simd::{Pair, Vector};
use crate::statistics::{LaneStatistics, Summary};
use crate::step::{rk4_step, Rk4, Stages};
pub use crate::track::BATCH;
use crate::track::{
    LaneForces, LaneOutputs, LanePass, LaneSums, LaneVector, ModalStep, PASS_PIECES,
};

/// Every lane of a batch: bits 0..[`BATCH`].
const ALL_LANES: u32 = (1 << BATCH) - 1;

/// One sample of each realisation of a batch: the fields of [`Sample`], lane by lane.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Samples {
    /// Roughness r, m.
    pub r: [f64; BATCH],
    /// f_v, N.
    pub fv: [f64; BATCH],
    /// f_l on the rail, N.
    pub fl: [f64; BATCH],
    /// f'_l on the wheel, N.
    pub flw: [f64; BATCH],
    /// x_w, m.
    pub xw: [f64; BATCH],
    /// x_w at the contact point, m.
    pub xwc: [f64; BATCH],
    /// x_r at the contact point, m.
    pub xr: [f64; BATCH],
    /// y_w, m.
    pub yw: [f64; BATCH],
    /// y_w at the contact point, m.
    pub ywc: [f64; BATCH],
    /// y_r at the contact point, m.
    pub yr: [f64; BATCH],
    /// theta_r, rad.
    pub theta: [f64; BATCH],
    /// y_m, m.
    pub ym: [f64; BATCH],
    /// k_T, N/m.
    pub kt: [f64; BATCH],
    /// c, N s/m.
    pub c: [f64; BATCH],
}

impl Samples {
    /// The sample of lane `l`.
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Sample {
        Sample {
            r: self.r[l],
            fv: self.fv[l],
            fl: self.fl[l],
            flw: self.flw[l],
            xw: self.xw[l],
            xwc: self.xwc[l],
            xr: self.xr[l],
            yw: self.yw[l],
            ywc: self.ywc[l],
            yr: self.yr[l],
            theta: self.theta[l],
            ym: self.ym[l],
            kt: self.kt[l],
            c: self.c[l],
        }
    }

    /// Set lane `l` to `s`.
    fn set_lane(&mut self, l: usize, s: &Sample) {
        self.r[l] = s.r;
        self.fv[l] = s.fv;
        self.fl[l] = s.fl;
        self.flw[l] = s.flw;
        self.xw[l] = s.xw;
        self.xwc[l] = s.xwc;
        self.xr[l] = s.xr;
        self.yw[l] = s.yw;
        self.ywc[l] = s.ywc;
        self.yr[l] = s.yr;
        self.theta[l] = s.theta;
        self.ym[l] = s.ym;
        self.kt[l] = s.kt;
        self.c[l] = s.c;
    }
}

/// Receives every sample of a batched run (sample i at t = i dt), in order.
pub trait BatchObserver {
    /// Sample `i` of the lanes whose bit is set in `live` (bit l: lane l); the other lanes'
    /// values mean nothing (padding, or a realisation that has failed).
    fn observe(&mut self, i: usize, s: &Samples, live: u32);
}

/// One scalar observer per lane: lane l's samples go to `self[l]`, exactly as its scalar run
/// would send them.
impl<O: Observer> BatchObserver for [O; BATCH] {
    #[inline(always)]
    fn observe(&mut self, i: usize, s: &Samples, live: u32) {
        for (l, o) in self.iter_mut().enumerate() {
            if live & (1 << l) != 0 {
                o.observe(i, &s.lane(l));
            }
        }
    }
}

/// Preallocated buffers of a batched run (reused from run to run: nothing is allocated while
/// stepping).
#[derive(Debug, Clone)]
pub struct BatchWorkspace {
    /// The batched state: state j of the scalar layout, lane by lane.
    x: Vec<[f64; BATCH]>,
    /// The lanes' roughness, interleaved: `rough[i][l]`.
    rough: Vec<[f64; BATCH]>,
    /// The scalar kernel's buffers (for the models it runs realisation by realisation).
    scalar: Workspace,
}

impl BatchWorkspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> BatchWorkspace {
        BatchWorkspace {
            x: vec![[0.0; BATCH]; model.len()],
            rough: Vec::new(),
            scalar: Workspace::new(model),
        }
    }

    /// Whether these buffers are `model`'s (its state length and split, see `Workspace::fits`).
    pub(crate) fn fits(&self, model: &Model) -> bool {
        self.x.len() == model.len() && self.scalar.fits(model)
    }

    /// The final state of lane `l` after a successful run (the scalar layout, as
    /// [`Workspace::state`]).
    pub fn state(&self, l: usize) -> Vec<f64> {
        self.x.iter().map(|v| v[l]).collect()
    }
}

/// The statistics of every lane over the samples `i >= start`: [`crate::statistics::Windowed`]
/// of a batch, keeping no series.
struct LaneWindowed {
    start: usize,
    stats: LaneStatistics<BATCH>,
}

impl BatchObserver for LaneWindowed {
    #[inline(always)]
    fn observe(&mut self, i: usize, s: &Samples, live: u32) {
        if i >= self.start {
            self.stats.push(&s.fv, &s.fl, &s.yw, live);
        }
    }
}

/// Lane `l` of one [`Samples`] sent to a [`BatchObserver`]: a scalar run seen as one lane.
struct OneLane<'a, O> {
    obs: &'a mut O,
    lane: usize,
    samples: Samples,
}

impl<O: BatchObserver> Observer for OneLane<'_, O> {
    #[inline(always)]
    fn observe(&mut self, i: usize, s: &Sample) {
        self.samples.set_lane(self.lane, s);
        self.obs.observe(i, &self.samples, 1 << self.lane);
    }
}

/// The contact forces of one stage, lane-wise ([`Model::sample`]).
#[derive(Clone, Copy)]
struct LaneContact<S> {
    fv: S,
    fl: S,
    flw: S,
    kt: S,
    c: S,
}

/// The wheel and small-mass states x_w, dx_w/dt, y_w, dy_w/dt, y_m, dy_m/dt, lane-wise.
type Mech<S> = [S; 6];

/// A mask vector with lane l set where bit l of `bits` is.
#[inline(always)]
fn lane_mask<S: Vector<BATCH>>(bits: u32) -> S {
    let mut m = [0.0; BATCH];
    for (l, v) in m.iter_mut().enumerate() {
        if bits & (1 << l) != 0 {
            *v = f64::from_bits(u64::MAX);
        }
    }
    S::load(&m)
}

impl Model {
    /// Run one batch of 1 to [`BATCH`] realisations of this model from static equilibrium, each
    /// over its own roughness (all of one length, sampled at t = i dt), sending every sample to
    /// `obs`. Each realisation's samples, errors and final state ([`BatchWorkspace::state`]) are
    /// those of [`Model::run`] on its roughness, bit for bit.
    ///
    /// The outer error is the batch's (a bad `dt`, no realisations or too many, lengths that
    /// differ, the workspace of another model, or `dt` outside the RK4 stability limit when
    /// `opts.check_step`); the inner results are the realisations', in order.
    pub fn run_batch<O: BatchObserver>(
        &self,
        roughness: &[&[f64]],
        dt: f64,
        opts: &RunOptions,
        ws: &mut BatchWorkspace,
        obs: &mut O,
    ) -> Result<Vec<Result<()>>> {
        positive("dt", dt)?;
        if roughness.is_empty() || roughness.len() > BATCH {
            return Err(Error::param(
                "roughness",
                format!(
                    "a batch holds 1 to {BATCH} realisations, got {}",
                    roughness.len()
                ),
            ));
        }
        let n = roughness[0].len();
        if let Some(r) = roughness.iter().find(|r| r.len() != n) {
            return Err(Error::param(
                "roughness",
                format!(
                    "the realisations of a batch must have one length, got {n} and {}",
                    r.len()
                ),
            ));
        }
        if !ws.fits(self) {
            return Err(Error::param("workspace", "was made for another model"));
        }
        if opts.check_step {
            self.check_step(dt)?;
        }
        let opts = RunOptions {
            check_step: false,
            ..opts.clone()
        };
        let mut out: Vec<Result<()>> = roughness.iter().map(|r| validate_input(r, dt)).collect();
        let step = match &self.dynamics {
            Dynamics::Modal(t) if self.flex.is_none() => t.step(dt),
            _ => {
                // The scalar kernel, one realisation after the other.
                for (l, (r, o)) in roughness.iter().zip(out.iter_mut()).enumerate() {
                    if o.is_err() {
                        continue;
                    }
                    let mut one = OneLane {
                        obs: &mut *obs,
                        lane: l,
                        samples: Samples::default(),
                    };
                    *o = self.run(r, dt, &opts, &mut ws.scalar, &mut one);
                    if o.is_ok() {
                        for (x, v) in ws.x.iter_mut().zip(ws.scalar.state()) {
                            x[l] = *v;
                        }
                    }
                }
                return Ok(out);
            }
        };
        // Interleave the roughness, sample by sample (each row written once, the lanes read in
        // step); padding and invalid lanes get zero roughness. (Every lane of every sample is
        // written: the buffer is kept from run to run, not cleared.)
        ws.rough.resize(n, [0.0; BATCH]);
        let mut live = 0;
        let mut src: [&[f64]; BATCH] = [&[]; BATCH];
        for l in 0..BATCH {
            if let (Some(r), Some(Ok(()))) = (roughness.get(l), out.get(l)) {
                live |= 1 << l;
                src[l] = r; // n samples, checked above
            }
        }
        for (i, row) in ws.rough.iter_mut().enumerate() {
            for (v, r) in row.iter_mut().zip(&src) {
                *v = r.get(i).copied().unwrap_or(0.0);
            }
        }
        if live == 0 {
            return Ok(out);
        }
        let mut errors: [Option<Error>; BATCH] = Default::default();
        self.run_lanes_dispatch(&step, dt, &opts, ws, obs, live, &mut errors);
        for (o, e) in out.iter_mut().zip(errors) {
            if let Some(e) = e {
                *o = Err(e);
            }
        }
        Ok(out)
    }

    /// The [`Summary`] of the samples `i >= settle` of each realisation in `roughness` (any
    /// number, all of one length), run [`BATCH`] at a time by [`Model::run_batch`]: each as
    /// [`Model::record`] would give it with nothing recorded. The outer error is the batch's,
    /// as for [`Model::run_batch`].
    pub fn summaries(
        &self,
        roughness: &[&[f64]],
        dt: f64,
        opts: &RunOptions,
        settle: usize,
    ) -> Result<Vec<Result<Summary>>> {
        let mut ws = BatchWorkspace::new(self);
        let mut out = Vec::with_capacity(roughness.len());
        let mut opts = opts.clone();
        for lanes in roughness.chunks(BATCH) {
            let mut obs = LaneWindowed {
                start: settle,
                stats: LaneStatistics::new(self.load),
            };
            let res = self.run_batch(lanes, dt, &opts, &mut ws, &mut obs)?;
            // dt is checked once.
            opts.check_step = false;
            out.extend(
                res.into_iter()
                    .enumerate()
                    .map(|(l, r)| r.map(|()| obs.stats.summary(l))),
            );
        }
        Ok(out)
    }

    /// The batched step loop compiled for the widest SIMD the CPU offers (as
    /// `Model::run_dispatch`: the same bits either way).
    #[allow(clippy::too_many_arguments)]
    fn run_lanes_dispatch<O: BatchObserver>(
        &self,
        step: &ModalStep,
        dt: f64,
        opts: &RunOptions,
        ws: &mut BatchWorkspace,
        obs: &mut O,
        live: u32,
        errors: &mut [Option<Error>; BATCH],
    ) {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::is_x86_feature_detected as has;
            if !opts.portable_simd && has!("avx2") && has!("fma") {
                if opts.avx512 && has!("avx512f") && has!("avx512dq") {
                    // SAFETY: the CPU supports AVX-512F, AVX-512DQ, AVX2 and FMA, checked just
                    // above.
                    return unsafe { self.run_lanes_avx512(step, dt, opts, ws, obs, live, errors) };
                }
                // SAFETY: the CPU supports AVX2 and FMA, checked just above.
                return unsafe { self.run_lanes_avx2(step, dt, opts, ws, obs, live, errors) };
            }
        }
        self.run_lanes::<Pair<wide::f64x4>, O>(step, dt, opts, ws, obs, live, errors)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    fn run_lanes_avx2<O: BatchObserver>(
        &self,
        step: &ModalStep,
        dt: f64,
        opts: &RunOptions,
        ws: &mut BatchWorkspace,
        obs: &mut O,
        live: u32,
        errors: &mut [Option<Error>; BATCH],
    ) {
        self.run_lanes::<Pair<crate::simd::Avx>, O>(step, dt, opts, ws, obs, live, errors)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    fn run_lanes_avx512<O: BatchObserver>(
        &self,
        step: &ModalStep,
        dt: f64,
        opts: &RunOptions,
        ws: &mut BatchWorkspace,
        obs: &mut O,
        live: u32,
        errors: &mut [Option<Error>; BATCH],
    ) {
        self.run_lanes::<crate::simd::Avx512, O>(step, dt, opts, ws, obs, live, errors)
    }

    /// The contact forces of one stage in every lane ([`Model::sample`]): eq. (7), (11), (13)
    /// from the approach d = x_w - x_r - r, zero where d <= 0 (loss of contact), and eq. (8a-b).
    #[inline(always)]
    fn lane_contact<S: Vector<BATCH>>(&self, xr: S, yr: S, m: &Mech<S>, r: S) -> LaneContact<S> {
        let zero = S::splat(0.0);
        let d = m[XW] - xr - r;
        let contact = d.gt(zero);
        // ContactLaw::eval: sq = d^(1/2); f_v = (C_H d) sq, k_T = kt sq, c = c d. The square
        // root of a negative d is NaN, and blended away.
        let sq = d.sqrt();
        let fv = contact.select(S::splat(self.law.ch) * d * sq, zero);
        let kt = contact.select(S::splat(self.law.kt) * sq, zero);
        let c = contact.select(S::splat(self.law.c) * d, zero);
        let (fl, flw) = if self.lateral {
            (kt * (m[YM] - yr), c * (m[VYW] - m[VM]))
        } else {
            (zero, zero)
        };
        LaneContact { fv, fl, flw, kt, c }
    }

    /// d/dt of the wheel and small-mass states ([`Model::mech_derivative`]): eq. (5), (6), (8d).
    #[inline(always)]
    fn lane_derivative<S: Vector<BATCH>>(&self, m: &Mech<S>, s: &LaneContact<S>) -> Mech<S> {
        [
            m[VXW],
            (S::splat(self.load) - s.fv) * S::splat(self.inv_mwx), // eq. (5)
            m[VYW],
            // (-f'_l) M_wy^-1 of the scalar code: IEEE rounding is symmetric in sign, so
            // f'_l (-M_wy^-1) is the same number.
            s.flw * S::splat(-self.inv_mwy), // eq. (6)
            m[VM],
            (s.flw - s.fl) * S::splat(self.inv_m), // eq. (8d)
        ]
    }

    /// The lanes whose sample may fail [`Model::guard`]: a non-finite value, a runaway force, or
    /// the small-mass mode near the RK4 limit (the guard's own cheap test); the guard itself then
    /// decides, lane by lane.
    #[inline(always)]
    fn lane_suspects<S: Vector<BATCH>>(
        &self,
        s: &LaneContact<S>,
        m: &Mech<S>,
        xr: S,
        yr: S,
        dt: f64,
        limit: S,
    ) -> u32 {
        // The guard's sum, in its order (f_v + f_l + f'_l + x_w + x_r + y_w + y_r + y_m + x_wc +
        // y_wc; rigid wheel: x_wc = x_w, y_wc = y_w).
        let sum = s.fv + s.fl + s.flw + m[XW] + xr + m[YW] + yr + m[YM] + m[XW] + m[YW];
        let finite = sum.abs().lt(S::splat(f64::INFINITY)).bits();
        let runaway =
            s.fv.gt(limit)
                .or(s.fl.abs().gt(limit))
                .or(s.flw.abs().gt(limit))
                .bits();
        let mut suspects = (!finite & ALL_LANES) | runaway;
        if self.lateral {
            let (dt, one, inv_m) = (S::splat(dt), S::splat(1.0), S::splat(self.inv_m));
            suspects |= (s.c * dt * inv_m)
                .gt(one)
                .or((s.kt * dt * dt * inv_m).gt(one))
                .bits();
        }
        suspects
    }

    /// [`Model::guard`] on sample `i` of each lane in `suspects`: a failure is the lane's error,
    /// and takes it out of `live` into `failed`.
    #[cold]
    #[allow(clippy::too_many_arguments)]
    fn guard_lanes(
        &self,
        smp: &Samples,
        i: usize,
        dt: f64,
        limit: f64,
        suspects: u32,
        live: &mut u32,
        failed: &mut u32,
        errors: &mut [Option<Error>; BATCH],
    ) {
        for (l, e) in errors.iter_mut().enumerate() {
            if suspects & *live & (1 << l) != 0 {
                if let Err(err) = self.guard(&smp.lane(l), i, dt, limit) {
                    *e = Some(err);
                    *live &= !(1 << l);
                    *failed |= 1 << l;
                }
            }
        }
    }

    /// The lanes' [`Samples`] of one stage.
    #[inline(always)]
    fn lane_samples<S: Vector<BATCH>>(
        s: &LaneContact<S>,
        m: &Mech<S>,
        xr: S,
        yr: S,
        theta: S,
        r: S,
    ) -> Samples {
        let (xw, yw) = (m[XW].to_array(), m[YW].to_array());
        Samples {
            r: r.to_array(),
            fv: s.fv.to_array(),
            fl: s.fl.to_array(),
            flw: s.flw.to_array(),
            xw,
            xwc: xw,
            xr: xr.to_array(),
            yw,
            ywc: yw,
            yr: yr.to_array(),
            theta: theta.to_array(),
            ym: m[YM].to_array(),
            kt: s.kt.to_array(),
            c: s.c.to_array(),
        }
    }

    /// The batched step loop: [`Model::run`]'s modal loop (`integrate/modal.rs`, rigid wheel)
    /// with every scalar a vector of lanes, the same RK4 stage chain ([`rk4_step`]). `live`: the
    /// lanes to run; `errors`: each lane's failure.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn run_lanes<S: LaneVector, O: BatchObserver>(
        &self,
        step: &ModalStep,
        dt: f64,
        opts: &RunOptions,
        ws: &mut BatchWorkspace,
        obs: &mut O,
        mut live: u32,
        errors: &mut [Option<Error>; BATCH],
    ) {
        let st = self.static_state();
        let limit = opts.runaway_factor * self.load;
        let steps = ws.rough.len() - 1;
        let h = Rk4::new(dt).splat::<S>();
        let zero = S::splat(0.0);
        let BatchWorkspace { x, rough, .. } = ws;
        let (xt, xmb) = x.split_at_mut(self.mech);
        for (v, s) in xt.iter_mut().zip(&st) {
            *v = [*s; BATCH];
        }
        let mut st_m: Mech<S> = [S::splat(0.0); 6];
        for (v, s) in st_m.iter_mut().zip(&st[self.mech..]) {
            *v = S::splat(*s);
        }
        let mut xm = st_m;
        // As the scalar loop: y the current step's stage outputs, d D(z) of the state the pending
        // pass gives, prev the forces it applies. Every lane starts at the same static state.
        let (y0, d0) = step.start(&st[..self.mech]);
        let (y0, d0) = (LaneOutputs::<S>::splat(&y0), LaneOutputs::<S>::splat(&d0));
        let (mut y, mut d) = (y0, d0);
        let mut prev = LaneForces::<S> {
            fv: [zero; 4],
            fl: [zero; 4],
        };
        let rest = LaneForces::<S>::constant(self.load);
        let lp = step.lane_pass();
        let vlimit = S::splat(limit);
        // Lanes failed in this step, reset at its end.
        let mut failed = 0u32;
        // The pass's accumulators, zeroed once: every column overwrites its own sums each step
        // and the sums of no column stay +0 (see `ModalStep::lane_sums`), so each step sees what
        // freshly zeroed sums would give, without clearing 3 KB per step.
        let mut sums = step.lane_sums::<S>();
        for i in 0..steps {
            let e = step.lane_inputs(&prev);
            let mut f = LaneForces::<S> {
                fv: [zero; 4],
                fl: [zero; 4],
            };
            let (r0, r1) = (S::load(&rough[i]), S::load(&rough[i + 1]));
            let rh = S::splat(0.5) * (r0 + r1);
            let mut c = LaneStages {
                model: self,
                step,
                lp: &lp,
                obs: &mut *obs,
                xt: &mut *xt,
                y: &y,
                f: &mut f,
                e: &e,
                sums: &mut sums,
                r: [r0, rh, rh, r1],
                live: &mut live,
                failed: &mut failed,
                errors: &mut *errors,
                i,
                dt,
                limit,
                vlimit,
            };
            if rk4_step(&mut c, &mut xm, &h).is_err() {
                return; // no lane left
            }
            if i > 0 {
                d = step.reduce_lanes(&sums);
            }
            y = step.next_lanes(&d, &f);
            prev = f;
            if failed != 0 {
                // The failed lanes restart from the static equilibrium (the track at rest under
                // the static load) with zero roughness: finite, and unobserved.
                let mask = lane_mask::<S>(failed);
                for (v, s) in xt.iter_mut().zip(&st) {
                    for l in 0..BATCH {
                        if failed & (1 << l) != 0 {
                            v[l] = *s;
                        }
                    }
                }
                for r in rough[i + 1..].iter_mut() {
                    for l in 0..BATCH {
                        if failed & (1 << l) != 0 {
                            r[l] = 0.0;
                        }
                    }
                }
                for (v, s) in xm.iter_mut().zip(&st_m) {
                    *v = mask.select(*s, *v);
                }
                d = d.with_lanes(&d0, mask);
                for k in 0..4 {
                    prev.fv[k] = mask.select(rest.fv[k], prev.fv[k]);
                    prev.fl[k] = mask.select(rest.fl[k], prev.fl[k]);
                }
                y = y.with_lanes(&step.next_lanes(&d, &prev), mask);
                failed = 0;
            }
        }
        if steps > 0 {
            let e = step.lane_inputs(&prev);
            for piece in 0..PASS_PIECES {
                S::advance(&lp, xt, piece, &e, &mut sums);
            }
        }
        let r = S::load(&rough[steps]);
        let (xr, yr) = (y.x[0], y.y[0]);
        let s = self.lane_contact(xr, yr, &xm, r);
        let smp = Self::lane_samples(&s, &xm, xr, yr, y.theta, r);
        self.guard_lanes(&smp, steps, dt, limit, live, &mut live, &mut failed, errors);
        let mut xm_a = [[0.0; BATCH]; 6];
        for (a, v) in xm_a.iter_mut().zip(&xm) {
            v.store(a);
        }
        let xm = xm_a;
        for l in 0..BATCH {
            if live & (1 << l) == 0 {
                continue;
            }
            // The scalar kernel's last check: the first non-finite state, in its layout.
            let bad = xt
                .iter()
                .map(|v| v[l])
                .chain(xm.iter().map(|v| v[l]))
                .position(|v| !v.is_finite());
            if let Some(j) = bad {
                errors[l] = Some(Error::Diverged {
                    time: steps as f64 * dt,
                    step: steps,
                    reason: format!("state {j} is not finite"),
                });
                live &= !(1 << l);
            }
        }
        for (v, m) in xmb.iter_mut().zip(&xm) {
            *v = *m;
        }
        if live != 0 {
            obs.observe(steps, &smp, live);
        }
    }
}

/// The batched loop's work in [`rk4_step`] (step `i`): the lanes' contact at the closed form's
/// stage outputs, the lanes' guard and observer at stage 1, and the [`PASS_PIECES`] pieces of the
/// deferred pass over the track's modes spread through the stages.
struct LaneStages<'a, S: LaneVector, O> {
    model: &'a Model,
    step: &'a ModalStep,
    lp: &'a LanePass,
    obs: &'a mut O,
    /// The track state, per mode x lane.
    xt: &'a mut [[f64; BATCH]],
    /// As the scalar loop's: the stage outputs, this step's forces, the pending pass's block
    /// inputs and sums.
    y: &'a LaneOutputs<S>,
    f: &'a mut LaneForces<S>,
    e: &'a [[S; 4]; 3],
    sums: &'a mut LaneSums<S>,
    /// The roughness at the four stages.
    r: [S; 4],
    /// The lanes still running, those failed in this step, and each lane's failure.
    live: &'a mut u32,
    failed: &'a mut u32,
    errors: &'a mut [Option<Error>; BATCH],
    i: usize,
    dt: f64,
    limit: f64,
    vlimit: S,
}

impl<S: LaneVector, O> LaneStages<'_, S, O> {
    /// Piece `p` of the pass advancing the track from the previous step (see [`PASS_PIECES`]).
    #[inline(always)]
    fn piece(&mut self, p: usize) {
        if self.i > 0 {
            S::advance(self.lp, self.xt, p, self.e, self.sums);
        }
    }
}

impl<S: LaneVector, O: BatchObserver> Stages for LaneStages<'_, S, O> {
    type Mech = Mech<S>;
    type Contact = LaneContact<S>;
    /// No lane left.
    type Stop = ();

    #[inline(always)]
    fn contact(&mut self, k: usize, z: &Mech<S>) -> LaneContact<S> {
        let r = self.r[k];
        if k == 0 {
            return self.model.lane_contact(self.y.x[0], self.y.y[0], z, r);
        }
        let (xr, yr) = self.step.stage_outputs_lanes(k, self.y, self.f);
        self.piece(3 * k - 1);
        let s = self.model.lane_contact(xr, yr, z, r);
        self.piece(3 * k);
        s
    }

    #[inline(always)]
    fn observe(&mut self, x: &Mech<S>, s: &LaneContact<S>) -> std::result::Result<(), ()> {
        let (model, r) = (self.model, self.r[0]);
        let (xr, yr, theta) = (self.y.x[0], self.y.y[0], self.y.theta);
        let (i, dt, limit) = (self.i, self.dt, self.limit);
        let suspects = model.lane_suspects(s, x, xr, yr, dt, self.vlimit) & *self.live;
        if suspects != 0 {
            let smp = Model::lane_samples(s, x, xr, yr, theta, r);
            let (live, failed) = (&mut *self.live, &mut *self.failed);
            model.guard_lanes(&smp, i, dt, limit, suspects, live, failed, self.errors);
            if *self.live == 0 {
                return Err(());
            }
        }
        // Built after the guard's branch, which takes it by reference out of line: here only
        // the inlined observer reads it, so the fields it does not read are never stored.
        let smp = Model::lane_samples(s, x, xr, yr, theta, r);
        self.obs.observe(i, &smp, *self.live);
        Ok(())
    }

    #[inline(always)]
    fn keep(&mut self, k: usize, s: &LaneContact<S>) {
        if k == 0 {
            self.piece(0);
        }
        (self.f.fv[k], self.f.fl[k]) = (s.fv, s.fl);
    }

    #[inline(always)]
    fn derivative(&self, z: &Mech<S>, s: &LaneContact<S>) -> Mech<S> {
        self.model.lane_derivative(z, s)
    }

    #[inline(always)]
    fn after(&mut self, k: usize) {
        self.piece(3 * k + 1);
        const _: () = assert!(PASS_PIECES == 11);
    }
}
