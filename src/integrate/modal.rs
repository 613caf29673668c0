//! The step loop of the modal track (`docs/model.md`, "Time stepping"): the same RK4 as the
//! companion loop, with the track's stage outputs taken from [`ModalStep`]'s closed form. The
//! stage outputs of step i are known at its start (Y(z_i), from the previous step's pass and
//! forces), the four stages are scalar work, and the pass over the modes that advances z_(i-1) to
//! z_i runs one step behind, a quarter of the chunks in each stage, where it overlaps the contact
//! evaluations (nothing in step i waits for it).
//!
//! The same loop runs the moving contact ([`crate::moving`]): the vertical rail under the contact
//! is a [`Rail`], the modal track's own vertical block ([`TrackRail`]) or the rail modes of a
//! finite track under a moving wheel.

use crate::error::{Error, Result};
use crate::integrate::{RunOptions, Workspace};
use crate::model::{Model, Sample, MECH_STATES};
use crate::observe::Observer;
use crate::simd::F4;
use crate::step::{rk4_chain, simd_dispatch, Rk4, WheelPart};
use crate::track::{ModalStep, ModalTrack, StageForces};
use crate::wheel::WheelStep;

/// The vertical rail under the contact, as the modal loop sees it.
pub(crate) trait Rail {
    /// The sample of stage `k` (0-based) at the track's contact-point outputs `out` (x_r
    /// without the rail's own part, y_r, theta_r), the wheel and small-mass states `m` and the roughness
    /// `r`; `f` holds the step's stage forces before stage `k`, `fp` is the previous stage's f_v.
    #[allow(clippy::too_many_arguments)]
    fn sample<S: F4, W: WheelPart<S>>(
        &self,
        w: &W,
        model: &Model,
        k: usize,
        out: (f64, f64, f64),
        m: &[f64],
        r: f64,
        f: &StageForces,
        fp: f64,
    ) -> Sample;
    /// After step `i` under the stage forces `f`: the rail to the next step.
    fn end_step<S: F4>(&mut self, i: usize, f: &StageForces);
    /// The rail's own states (after the model's in the final finiteness check).
    fn states(&self) -> &[f64];
}

/// The modal track's own vertical block: nothing to add.
pub(crate) struct TrackRail;

impl Rail for TrackRail {
    #[inline(always)]
    fn sample<S: F4, W: WheelPart<S>>(
        &self,
        w: &W,
        model: &Model,
        k: usize,
        out: (f64, f64, f64),
        m: &[f64],
        r: f64,
        _f: &StageForces,
        _fp: f64,
    ) -> Sample {
        w.sample(model, k, out.0, out.1, out.2, m, r)
    }
    #[inline(always)]
    fn end_step<S: F4>(&mut self, _i: usize, _f: &StageForces) {}
    #[inline(always)]
    fn states(&self) -> &[f64] {
        &[]
    }
}

impl Model {
    /// [`Model::run`] on the modal track `t`, stepped in closed form ([`ModalStep`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn run_modal<O: Observer>(
        &self,
        t: &ModalTrack,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        ws: &mut Workspace,
        obs: &mut O,
        wheel: Option<&WheelStep>,
    ) -> Result<()> {
        let step = t.step(dt);
        ws.x.copy_from_slice(&self.static_state());
        let x = &mut ws.x[..];
        let portable = opts.portable_simd;
        modal_dispatch(
            self, &step, roughness, dt, opts, x, obs, TrackRail, wheel, portable,
        )
    }
}

simd_dispatch! {
    /// The modal loop of `model` from the state `x` (track, wheel and small mass, wheel modes)
    /// with the vertical rail `rail`, compiled for the CPU's SIMD ([`simd_dispatch!`]).
    pub(crate) fn modal_dispatch<O: Observer, R: Rail>(
        model: &Model,
        step: &ModalStep,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        x: &mut [f64],
        obs: &mut O,
        rail: R,
    ) -> Result<()> => modal_loop;
}

/// The modal loop (see the module docs), compiled into [`modal_dispatch`]'s instantiations.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn modal_loop<O: Observer, R: Rail, S: F4, W: WheelPart<S>>(
    model: &Model,
    step: &ModalStep,
    roughness: &[f64],
    dt: f64,
    opts: &RunOptions,
    x: &mut [f64],
    obs: &mut O,
    mut rail: R,
    mut w: W,
) -> Result<()> {
    let limit = opts.runaway_factor * model.load;
    let steps = roughness.len() - 1;
    let h = Rk4::new(dt);
    let (xt, xm) = x.split_at_mut(model.mech);
    // The wheel and small-mass states, and the wheel modes' (none for a rigid wheel).
    let Some((xm, xq)) = xm.split_first_chunk_mut::<MECH_STATES>() else {
        unreachable!("the state holds the wheel and small-mass states")
    };
    w.begin(xq);
    let nc = step.chunks();
    let cut = [0, nc / 4, nc / 2, (3 * nc) / 4, nc];
    // y: the stage outputs of the current step; d: D(z) of the state the pending pass
    // produces; prev: the forces that pass applies.
    let (mut y, mut d) = step.start(xt);
    let mut prev = StageForces::default();
    for i in 0..steps {
        let mut sums = step.sums::<S>();
        let e = step.inputs(&prev);
        let mut f = StageForces::default();
        let (r0, r1) = (roughness[i], roughness[i + 1]);
        let rh = 0.5 * (r0 + r1);
        let pass = i > 0;
        let r = [r0, rh, rh, r1];
        rk4_chain! {
            x: &mut *xm,
            h: &h,
            contact(k, z) => {
                let (xr, yr, theta) = if k == 0 {
                    (y.x[0], y.y[0], y.theta)
                } else {
                    let (xr, yr) = step.stage_outputs(k, &y, &f);
                    (xr, yr, 0.0)
                };
                // The previous stage's f_v (the moving contact's first guess).
                let fp = if k > 0 {
                    f.fv[k - 1]
                } else if pass {
                    prev.fv[3]
                } else {
                    model.load
                };
                rail.sample(&w, model, k, (xr, yr, theta), z, r[k], &f, fp)
            },
            observe(_x, s) => {
                model.guard(s, i, dt, limit)?;
                obs.observe(i, s);
            },
            keep(k, s) => {
                (f.fv[k], f.fl[k]) = (s.fv, s.fl);
                w.record(k, s);
            },
            derivative(z, s) => model.mech_derivative(z, s, model.load),
            // The pass advancing the track (and the wheel's modes) to z_i, a quarter of the chunks
            // after each stage.
            after(k) => {
                if pass {
                    step.advance::<S>(xt, cut[k], cut[k + 1], &e, &mut sums);
                    match k {
                        0 => w.advance(xq, 0),
                        2 => w.advance(xq, 1),
                        3 => d = step.reduce(&sums),
                        _ => {}
                    }
                }
                if k == 3 {
                    w.end_step(pass);
                }
            },
        }
        // The track now holds z_i (with D(z_i) in d): the next step's outputs follow from
        // this step's forces.
        y = step.next::<S>(&d, &f);
        prev = f;
        rail.end_step::<S>(i, &f);
    }
    if steps > 0 {
        let mut sums = step.sums::<S>();
        step.advance::<S>(xt, 0, nc, &step.inputs(&prev), &mut sums);
        w.end_run(xq);
    }
    let (r, fp) = (roughness[steps], prev.fv[3]);
    let s = rail.sample(&w, model, 0, (y.x[0], y.y[0], y.theta), xm, r, &prev, fp);
    model.guard(&s, steps, dt, limit)?;
    if let Some(j) = x.iter().chain(rail.states()).position(|v| !v.is_finite()) {
        return Err(Error::Diverged {
            time: steps as f64 * dt,
            step: steps,
            reason: format!("state {j} is not finite"),
        });
    }
    obs.observe(steps, &s);
    Ok(())
}
