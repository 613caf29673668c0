//! Time-domain realisations of the track transfer functions, eq. (2)-(4), and the five-block track
//! at the contact point (section 3).
//!
//! Each block is a linear single-input single-output system dx/dt = A x + B f, y = C x, whose
//! derivative and output cost O(n) (no dense matrix-vector products):
//! - [`Realisation::Companion`]: the paper's eq. (3), x_1 = y (eq. 4):
//!   dx_i/dt = -a_i x_1 + x_(i+1) + b_i f (i < n), dx_n/dt = -a_n x_1 + b_n f.
//! - [`Realisation::Modal`]: H(s) = sum_k r_k / (s - p_k) realised in real block-diagonal form:
//!   a real pole p with residue r: dx/dt = p x + f, y += r x; a complex pair p = s + i w,
//!   r = al + i be: z = u + i v with dz/dt = p z + f, i.e. du/dt = s u - w v + f,
//!   dv/dt = w u + s v, and y += 2 (al u - be v).
//!
//! Both give the same input-output behaviour; the modal form is far better conditioned (the
//! companion states span ~1e-10 ... 1e45 for Table 2's torsional model).

use crate::simd::F4;
use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::tf::TransferFunction;

/// How a transfer function is realised in the time domain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Realisation {
    /// The paper's companion (observer canonical) form, eq. (3)-(4).
    Companion,
    /// Real block-diagonal modal form from poles and residues.
    #[default]
    Modal,
}

/// Poles closer than this (relative to their magnitude) are treated as repeated: the modal form
/// needs simple poles, and residues of nearly coincident poles lose all precision.
const REPEATED_POLE_TOLERANCE: f64 = 1e-7;
/// A pole whose imaginary part is below this fraction of its magnitude is taken as real. Real
/// roots come out of the real Schur form with an imaginary part of exactly 0 or ~1e-16.
const REAL_POLE_TOLERANCE: f64 = 1e-10;

/// A linear SISO block with O(n) derivative and output.
#[derive(Debug, Clone)]
pub enum Block {
    /// Companion form: `a` = a_1..a_n, `b` = b_1..b_n.
    Companion { a: Vec<f64>, b: Vec<f64> },
    /// Modal form: real poles (`rp`, residues `rr`) then complex pairs (`sig + i om`, twice the
    /// residue `2 al + 2 i be` stored as `al2`, `be2`); state = [real..., (u, v)...].
    Modal {
        rp: Vec<f64>,
        rr: Vec<f64>,
        sig: Vec<f64>,
        om: Vec<f64>,
        al2: Vec<f64>,
        be2: Vec<f64>,
    },
}

impl Block {
    /// Realise a (validated, stable) transfer function.
    pub fn new(tf: &TransferFunction, realisation: Realisation) -> Result<Block> {
        match realisation {
            Realisation::Companion => Ok(Block::Companion {
                a: tf.den.clone(),
                b: tf.num.clone(),
            }),
            Realisation::Modal => Self::modal(tf),
        }
    }

    fn modal(tf: &TransferFunction) -> Result<Block> {
        let pr = tf.poles_residues();
        for (i, &(p, _)) in pr.iter().enumerate() {
            for &(q, _) in &pr[i + 1..] {
                let sep = (p - q).norm() / p.norm().max(q.norm());
                if sep < REPEATED_POLE_TOLERANCE {
                    return Err(Error::RepeatedPole {
                        model: tf.name.clone(),
                        a: p,
                        b: q,
                        separation: sep,
                    });
                }
            }
        }
        let (mut rp, mut rr) = (Vec::new(), Vec::new());
        let (mut sig, mut om, mut al2, mut be2) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut n_lower = 0;
        for &(p, r) in &pr {
            if p.im.abs() <= REAL_POLE_TOLERANCE * p.norm() {
                rp.push(p.re);
                rr.push(r.re);
            } else if p.im > 0.0 {
                sig.push(p.re);
                om.push(p.im);
                al2.push(2.0 * r.re);
                be2.push(2.0 * r.im);
            } else {
                n_lower += 1;
            }
        }
        if n_lower != sig.len() {
            // The poles of a real polynomial come in conjugate pairs; anything else means the
            // root finder failed, which we refuse rather than realise wrongly.
            return Err(Error::RepeatedPole {
                model: tf.name.clone(),
                a: Complex64::new(f64::NAN, f64::NAN),
                b: Complex64::new(f64::NAN, f64::NAN),
                separation: 0.0,
            });
        }
        Ok(Block::Modal {
            rp,
            rr,
            sig,
            om,
            al2,
            be2,
        })
    }

    /// Number of states.
    pub fn len(&self) -> usize {
        match self {
            Block::Companion { a, .. } => a.len(),
            Block::Modal { rp, sig, .. } => rp.len() + 2 * sig.len(),
        }
    }

    /// Whether the block has no state (never, for a validated transfer function).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The output y = C x (eq. 4 for the companion form).
    #[inline(always)]
    pub fn output(&self, x: &[f64]) -> f64 {
        match self {
            Block::Companion { .. } => x[0],
            Block::Modal {
                rp,
                rr,
                sig,
                al2,
                be2,
                ..
            } => {
                let nr = rp.len();
                let (xr, xc) = x.split_at(nr);
                let mut y = 0.0;
                for (r, xi) in rr.iter().zip(xr) {
                    y += r * xi;
                }
                for ((a, b), uv) in al2.iter().zip(be2).zip(xc.chunks_exact(2)).take(sig.len()) {
                    y += a * uv[0] - b * uv[1];
                }
                y
            }
        }
    }

    /// dx/dt = A x + B f, written into `dx` (both slices of length [`Block::len`]).
    #[inline(always)]
    pub fn derivative(&self, x: &[f64], f: f64, dx: &mut [f64]) {
        match self {
            Block::Companion { a, b } => {
                let n = a.len();
                let x1 = x[0];
                for i in 0..n - 1 {
                    dx[i] = x[i + 1] - a[i] * x1 + b[i] * f;
                }
                dx[n - 1] = b[n - 1] * f - a[n - 1] * x1;
            }
            Block::Modal { rp, sig, om, .. } => {
                let nr = rp.len();
                let (xr, xc) = x.split_at(nr);
                let (dxr, dxc) = dx.split_at_mut(nr);
                for ((d, p), xi) in dxr.iter_mut().zip(rp).zip(xr) {
                    *d = p * xi + f;
                }
                for (((d, uv), s), w) in dxc
                    .chunks_exact_mut(2)
                    .zip(xc.chunks_exact(2))
                    .zip(sig)
                    .zip(om)
                {
                    d[0] = s * uv[0] - w * uv[1] + f;
                    d[1] = w * uv[0] + s * uv[1];
                }
            }
        }
    }

    /// The steady state under a constant input `f` (dx/dt = 0), written into `x`.
    pub fn steady_state(&self, f: f64, x: &mut [f64]) {
        match self {
            Block::Companion { a, b } => {
                let n = a.len();
                let x1 = b[n - 1] / a[n - 1] * f;
                x[0] = x1;
                for i in 0..n - 1 {
                    x[i + 1] = a[i] * x1 - b[i] * f;
                }
            }
            Block::Modal { rp, sig, om, .. } => {
                let nr = rp.len();
                for (xi, p) in x[..nr].iter_mut().zip(rp) {
                    *xi = -f / p;
                }
                for ((uv, s), w) in x[nr..].chunks_exact_mut(2).zip(sig).zip(om) {
                    let z = -f / Complex64::new(*s, *w);
                    uv[0] = z.re;
                    uv[1] = z.im;
                }
            }
        }
    }
}

/// Index of each of the five track blocks at the contact point (section 4, eq. 9-10).
pub mod blocks {
    /// H_v driven by f_v: gives x_rc.
    pub const V: usize = 0;
    /// H_ll driven by f_l: part of y_rc.
    pub const LL: usize = 1;
    /// H_lt driven by f_t: part of y_rc.
    pub const LT: usize = 2;
    /// H_tl (= H_lt) driven by f_l: part of theta_r.
    pub const TL: usize = 3;
    /// H_tt driven by f_t: part of theta_r.
    pub const TT: usize = 4;
}

/// The four track transfer functions of the contact point and their realisation.
#[derive(Debug, Clone)]
pub struct TrackModel {
    /// H_v, m/N.
    pub vertical: TransferFunction,
    /// H_ll, m/N.
    pub lateral: TransferFunction,
    /// H_lt = H_tl, m/(N m) = rad/N.
    pub cross: TransferFunction,
    /// H_tt, rad/(N m).
    pub torsional: TransferFunction,
    /// How every block is realised.
    pub realisation: Realisation,
}

impl TrackModel {
    /// Table 2 of the paper.
    pub fn paper(realisation: Realisation) -> TrackModel {
        let [vertical, lateral, cross, torsional] = crate::paper::table2();
        TrackModel {
            vertical,
            lateral,
            cross,
            torsional,
            realisation,
        }
    }

    /// The five blocks (V, LL, LT, TL, TT), eq. (9)-(10).
    pub fn blocks(&self, realisation: Realisation) -> Result<[Block; 5]> {
        Ok([
            Block::new(&self.vertical, realisation)?,
            Block::new(&self.lateral, realisation)?,
            Block::new(&self.cross, realisation)?,
            Block::new(&self.cross, realisation)?,
            Block::new(&self.torsional, realisation)?,
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};

    /// Dense (A, B, C) of a block, assembled from its O(n) derivative and output.
    fn dense(b: &Block) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
        let n = b.len();
        let mut a = DMatrix::zeros(n, n);
        let mut col = vec![0.0; n];
        let mut e = vec![0.0; n];
        let mut c = DVector::zeros(n);
        for j in 0..n {
            e.fill(0.0);
            e[j] = 1.0;
            b.derivative(&e, 0.0, &mut col);
            for i in 0..n {
                a[(i, j)] = col[i];
            }
            c[j] = b.output(&e);
        }
        e.fill(0.0);
        b.derivative(&e, 1.0, &mut col);
        (a, DVector::from_vec(col), c)
    }

    #[test]
    fn realisations_reproduce_the_transfer_function() {
        // C (sI - A)^-1 B must equal B(s)/A(s) for both realisations of every Table 2 model.
        for tf in crate::paper::table2() {
            for r in [Realisation::Companion, Realisation::Modal] {
                let blk = Block::new(&tf, r).unwrap();
                let (a, b, c) = dense(&blk);
                let n = blk.len();
                for f in [20.0, 300.0, 1450.0, 3650.0] {
                    let s = Complex64::new(0.0, 2.0 * std::f64::consts::PI * f);
                    let m = DMatrix::<Complex64>::identity(n, n) * s - a.map(Complex64::from);
                    let x = m.lu().solve(&b.map(Complex64::from)).unwrap();
                    let h: Complex64 = c.iter().zip(x.iter()).map(|(ci, xi)| ci * xi).sum();
                    let want = tf.eval(s);
                    // Companion (sI - A) solves lose ~cond(A) digits; 1e-6 relative is still
                    // orders below the 0.01 dB anyone could see.
                    assert!(
                        (h - want).norm() <= 1e-6 * want.norm(),
                        "{} {r:?} {f} Hz: {h} vs {want}",
                        tf.name
                    );
                }
            }
        }
    }

    #[test]
    fn steady_state_is_stationary_with_dc_gain_output() {
        for tf in crate::paper::table2() {
            for r in [Realisation::Companion, Realisation::Modal] {
                let blk = Block::new(&tf, r).unwrap();
                let n = blk.len();
                let (mut x, mut dx) = (vec![0.0; n], vec![0.0; n]);
                blk.steady_state(1e5, &mut x);
                blk.derivative(&x, 1e5, &mut dx);
                let y = blk.output(&x);
                let want = tf.dc_gain() * 1e5;
                // Output: a few roundings of the partial-fraction sum of DC gains.
                assert!((y - want).abs() <= 1e-10 * want.abs(), "{} {r:?}", tf.name);
                // Derivative: each entry cancels terms of size |a_i x_1|; zero to rounding.
                for (i, d) in dx.iter().enumerate() {
                    let scale = match &blk {
                        Block::Companion { a, .. } => {
                            (a[i] * x[0]).abs() + x.get(i + 1).map_or(0.0, |v| v.abs())
                        }
                        Block::Modal { .. } => 1e5,
                    };
                    assert!(
                        d.abs() <= 1e-13 * scale.max(1e-300),
                        "{} {r:?} dx[{i}] = {d}",
                        tf.name
                    );
                }
            }
        }
    }
}

/// Dynamics of the whole track at the contact point: what the model needs from it.
///
/// Inputs are the contact forces (f_v, f_l); the torque f_t = f_v delta + f_l h/2 (eq. 10) and the
/// contact-point kinematics (eq. 9) are folded in when the track is built, so the outputs are the
/// contact-point displacements x_r, y_r and the rotation theta_r.
pub trait TrackDynamics: Send + Sync {
    /// Number of states.
    fn len(&self) -> usize;
    /// Whether there are no states (never, for a validated track).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// (x_r, y_r, theta_r) at state `x`, eq. (9).
    fn outputs(&self, x: &[f64]) -> (f64, f64, f64) {
        self.outputs_simd::<wide::f64x4>(x)
    }
    /// [`TrackDynamics::outputs`] with the vector type `S` (see [`crate::simd`]).
    fn outputs_simd<S: F4>(&self, x: &[f64]) -> (f64, f64, f64);
    /// dx/dt under the forces f_v and f_l.
    fn derivative(&self, x: &[f64], fv: f64, fl: f64, dx: &mut [f64]);
    /// Steady state under constant f_v and f_l = 0.
    fn steady_state(&self, fv: f64, x: &mut [f64]);

    /// The free response (no forces) from the state `x0`: (x_r, y_r, theta_r) at t = i dt for
    /// i = 0..=steps, stepped exactly as [`crate::model::Model::run`] steps this realisation.
    /// Used to verify the stepping against the matrix exponential.
    fn free_response(&self, x0: &[f64], dt: f64, steps: usize) -> Vec<(f64, f64, f64)>;
}

/// A track stepped by fused RK4 stages over its state (the companion form; the modal form is
/// stepped in closed form by [`ModalStep`]).
pub trait FusedStages: TrackDynamics {
    /// One fused RK4 stage: k = dx/dt at `src` under (f_v, f_l); `acc` = w k (if `first`) or
    /// `acc` += w k; `dst` = `x0` + c k. Returns (x_r, y_r) at `dst`, the next stage's argument.
    #[allow(clippy::too_many_arguments)]
    fn stage<S: F4>(
        &self,
        x0: &[f64],
        src: &[f64],
        dst: &mut [f64],
        acc: &mut [f64],
        fv: f64,
        fl: f64,
        c: f64,
        w: f64,
        first: bool,
    ) -> (f64, f64);

    /// The last RK4 stage: `x0` += h6 (acc + k), k = dx/dt at `src` under (f_v, f_l). Returns
    /// (x_r, y_r, theta_r) of the new state.
    #[allow(clippy::too_many_arguments)]
    fn finish<S: F4>(
        &self,
        x0: &mut [f64],
        src: &[f64],
        acc: &[f64],
        fv: f64,
        fl: f64,
        h6: f64,
    ) -> (f64, f64, f64);
}

/// Weights of each of the five blocks (V, LL, LT, TL, TT): input = gv f_v + gl f_l (eq. 10), and
/// the block output's weight in x_r, y_r and theta_r (eq. 9).
struct Weights {
    gv: [f64; 5],
    gl: [f64; 5],
    wx: [f64; 5],
    wy: [f64; 5],
    wt: [f64; 5],
}

impl Weights {
    fn new(delta: f64, half_h: f64) -> Weights {
        Weights {
            gv: [1.0, 0.0, delta, 0.0, delta],
            gl: [0.0, 1.0, half_h, 1.0, half_h],
            wx: [1.0, 0.0, 0.0, delta, delta],
            wy: [0.0, 1.0, 1.0, half_h, half_h],
            wt: [0.0, 0.0, 0.0, 1.0, 1.0],
        }
    }
}

/// The paper's realisation: five companion blocks (eq. 3), each O(n).
#[derive(Debug, Clone)]
pub struct CompanionTrack {
    blocks: [Block; 5],
    offsets: [usize; 5],
    len: usize,
    delta: f64,
    half_h: f64,
}

impl CompanionTrack {
    /// Realise `track` for offset delta and half head height h/2.
    pub fn new(track: &TrackModel, delta: f64, half_h: f64) -> Result<CompanionTrack> {
        let blocks = track.blocks(Realisation::Companion)?;
        let mut offsets = [0; 5];
        let mut o = 0;
        for (k, b) in blocks.iter().enumerate() {
            offsets[k] = o;
            o += b.len();
        }
        Ok(CompanionTrack {
            blocks,
            offsets,
            len: o,
            delta,
            half_h,
        })
    }

    #[inline(always)]
    fn out(&self, k: usize, x: &[f64]) -> f64 {
        x[self.offsets[k]]
    }
}

impl TrackDynamics for CompanionTrack {
    fn len(&self) -> usize {
        self.len
    }

    #[inline(always)]
    fn outputs_simd<S: F4>(&self, x: &[f64]) -> (f64, f64, f64) {
        let xrc = self.out(blocks::V, x);
        let yrc = self.out(blocks::LL, x) + self.out(blocks::LT, x);
        let theta = self.out(blocks::TL, x) + self.out(blocks::TT, x);
        (xrc + self.delta * theta, yrc + self.half_h * theta, theta)
    }

    #[inline(always)]
    fn derivative(&self, x: &[f64], fv: f64, fl: f64, dx: &mut [f64]) {
        let ft = fv * self.delta + fl * self.half_h; // eq. (10)
        let inputs = [fv, fl, ft, fl, ft];
        for (k, blk) in self.blocks.iter().enumerate() {
            let o = self.offsets[k];
            let n = blk.len();
            blk.derivative(&x[o..o + n], inputs[k], &mut dx[o..o + n]);
        }
    }

    fn steady_state(&self, fv: f64, x: &mut [f64]) {
        let ft = fv * self.delta;
        let inputs = [fv, 0.0, ft, 0.0, ft];
        for (k, blk) in self.blocks.iter().enumerate() {
            let o = self.offsets[k];
            blk.steady_state(inputs[k], &mut x[o..o + blk.len()]);
        }
    }

    fn free_response(&self, x0: &[f64], dt: f64, steps: usize) -> Vec<(f64, f64, f64)> {
        type S = wide::f64x4;
        let mut x = x0.to_vec();
        let (mut za, mut zb, mut acc) = (x.clone(), x.clone(), x.clone());
        let mut out = vec![self.outputs(&x)];
        let (h2, h6) = (0.5 * dt, dt / 6.0);
        for _ in 0..steps {
            self.stage::<S>(&x, &x, &mut za, &mut acc, 0.0, 0.0, h2, 1.0, true);
            self.stage::<S>(&x, &za, &mut zb, &mut acc, 0.0, 0.0, h2, 2.0, false);
            self.stage::<S>(&x, &zb, &mut za, &mut acc, 0.0, 0.0, dt, 2.0, false);
            out.push(self.finish::<S>(&mut x, &za, &acc, 0.0, 0.0, h6));
        }
        out
    }
}

impl FusedStages for CompanionTrack {
    #[inline(always)]
    fn stage<S: F4>(
        &self,
        x0: &[f64],
        src: &[f64],
        dst: &mut [f64],
        acc: &mut [f64],
        fv: f64,
        fl: f64,
        c: f64,
        w: f64,
        first: bool,
    ) -> (f64, f64) {
        let ft = fv * self.delta + fl * self.half_h; // eq. (10)
        let inputs = [fv, fl, ft, fl, ft];
        for (k, blk) in self.blocks.iter().enumerate() {
            let Block::Companion { a, b } = blk else {
                unreachable!("companion track holds companion blocks")
            };
            let o = self.offsets[k];
            let n = a.len();
            let (s, d, ac) = (&src[o..o + n], &mut dst[o..o + n], &mut acc[o..o + n]);
            let (x0, f, x1) = (&x0[o..o + n], inputs[k], s[0]);
            // Eq. (3): dx_i/dt = x_(i+1) - a_i x_1 + b_i f; dx_n/dt = b_n f - a_n x_1.
            for i in 0..n {
                let next = if i + 1 < n { s[i + 1] } else { 0.0 };
                let kk = next - a[i] * x1 + b[i] * f;
                ac[i] = if first { w * kk } else { ac[i] + w * kk };
                d[i] = x0[i] + c * kk;
            }
        }
        let (xr, yr, _) = self.outputs(dst);
        (xr, yr)
    }

    #[inline(always)]
    fn finish<S: F4>(
        &self,
        x0: &mut [f64],
        src: &[f64],
        acc: &[f64],
        fv: f64,
        fl: f64,
        h6: f64,
    ) -> (f64, f64, f64) {
        let ft = fv * self.delta + fl * self.half_h; // eq. (10)
        let inputs = [fv, fl, ft, fl, ft];
        for (k, blk) in self.blocks.iter().enumerate() {
            let Block::Companion { a, b } = blk else {
                unreachable!("companion track holds companion blocks")
            };
            let o = self.offsets[k];
            let n = a.len();
            let (s, ac, x) = (&src[o..o + n], &acc[o..o + n], &mut x0[o..o + n]);
            let (f, x1) = (inputs[k], s[0]);
            for i in 0..n {
                let next = if i + 1 < n { s[i + 1] } else { 0.0 };
                let kk = next - a[i] * x1 + b[i] * f;
                x[i] += h6 * (ac[i] + kk);
            }
        }
        self.outputs(x0)
    }
}

/// Modes per chunk of the flattened modal track (the SIMD width the loops are written for).
pub const LANES: usize = 4;

type Lanes = [f64; LANES];

/// Parameters of [`LANES`] modes, stored lane-wise.
#[derive(Debug, Clone, Copy)]
struct Chunk {
    /// Pole real part sigma and imaginary part omega (omega = 0 for a real pole).
    sig: Lanes,
    om: Lanes,
    /// Input mix: the mode is driven by gv f_v + gl f_l.
    gv: Lanes,
    gl: Lanes,
    /// Output weights on u and v, in x_r, y_r and theta_r.
    cxu: Lanes,
    cxv: Lanes,
    cyu: Lanes,
    cyv: Lanes,
    ctu: Lanes,
    ctv: Lanes,
    /// Output weights on u and v in the block's own output (before eq. 9's weights).
    cu: Lanes,
    cv: Lanes,
    /// The block ([`blocks`]) all four lanes belong to.
    block: usize,
}

/// A chunk's parameters loaded as vectors.
struct ChunkV<S> {
    sig: S,
    om: S,
    gv: S,
    gl: S,
}

impl Chunk {
    #[inline(always)]
    fn dyn_v<S: F4>(&self) -> ChunkV<S> {
        ChunkV {
            sig: S::load(&self.sig),
            om: S::load(&self.om),
            gv: S::load(&self.gv),
            gl: S::load(&self.gl),
        }
    }
}

/// All five blocks in modal form, flattened into chunks of [`LANES`] modes: every mode knows its
/// input mix (gv f_v + gl f_l, eq. 10) and its weights in x_r, y_r and theta_r (eq. 9), so one
/// pass over the modes gives a stage's derivative, the next stage's argument and its outputs.
///
/// A complex pair p = sig + i om with residue r = al + i be is z = u + i v with
/// dz/dt = p z + input and contribution 2 Re(r z) = 2 al u - 2 be v. A real pole is a mode with
/// om = 0 whose v stays 0. Each block starts a new chunk; the unused lanes of its last chunk are
/// inert (sig = -1, all weights 0, state 0). State layout: chunk c holds u in [8c, 8c+4) and v in
/// [8c+4, 8c+8).
///
/// The loops use plain SIMD multiplies and adds (never fused multiply-adds), so every lane rounds
/// exactly as scalar code would and results do not depend on the SIMD width.
#[derive(Debug, Clone)]
pub struct ModalTrack {
    chunks: Vec<Chunk>,
    modes: usize,
    delta: f64,
    half_h: f64,
}

/// One chunk of state: u (4 lanes) then v (4 lanes).
type ChunkState = [f64; 2 * LANES];

#[inline(always)]
fn load<S: F4>(x: &ChunkState) -> (S, S) {
    let (u, v) = x.split_at(LANES);
    (
        S::load(u.try_into().expect("LANES")),
        S::load(v.try_into().expect("LANES")),
    )
}

#[inline(always)]
fn store<S: F4>(x: &mut ChunkState, u: S, v: S) {
    let (a, b) = x.split_at_mut(LANES);
    u.store(a.try_into().expect("LANES"));
    v.store(b.try_into().expect("LANES"));
}

#[inline(always)]
fn chunks(x: &[f64]) -> &[ChunkState] {
    x.as_chunks::<{ 2 * LANES }>().0
}

#[inline(always)]
fn chunks_mut(x: &mut [f64]) -> &mut [ChunkState] {
    x.as_chunks_mut::<{ 2 * LANES }>().0
}

impl ModalTrack {
    /// Realise `track` for offset delta and half head height h/2.
    pub fn new(track: &TrackModel, delta: f64, half_h: f64) -> Result<ModalTrack> {
        let blocks = track.blocks(Realisation::Modal)?;
        let w = Weights::new(delta, half_h);
        // Per mode: sig, om, gv, gl, the weights on u and v in x_r, y_r, theta_r, then in the
        // block output. Each block starts a new chunk, so every chunk has one input and one
        // output signal (what [`ModalStep`] relies on).
        let inert = [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut modes: Vec<[f64; 12]> = Vec::new();
        let mut block_of: Vec<usize> = Vec::new();
        for (k, blk) in blocks.iter().enumerate() {
            let Block::Modal {
                rp,
                rr,
                sig,
                om,
                al2,
                be2,
            } = blk
            else {
                unreachable!("blocks realised as modal")
            };
            let mut push = |s: f64, o: f64, cu: f64, cv: f64| {
                modes.push([
                    s,
                    o,
                    w.gv[k],
                    w.gl[k],
                    cu * w.wx[k],
                    cv * w.wx[k],
                    cu * w.wy[k],
                    cv * w.wy[k],
                    cu * w.wt[k],
                    cv * w.wt[k],
                    cu,
                    cv,
                ])
            };
            for (p, r) in rp.iter().zip(rr) {
                push(*p, 0.0, *r, 0.0);
            }
            for j in 0..sig.len() {
                // y_block = 2 (al u - be v) = al2 u - be2 v.
                push(sig[j], om[j], al2[j], -be2[j]);
            }
            while !modes.len().is_multiple_of(LANES) {
                modes.push(inert);
            }
            block_of.resize(modes.len() / LANES, k);
        }
        let n = blocks
            .iter()
            .map(|b| match b {
                Block::Modal { rp, sig, .. } => rp.len() + sig.len(),
                Block::Companion { .. } => unreachable!("blocks realised as modal"),
            })
            .sum();
        let chunks = (0..modes.len() / LANES)
            .map(|c| {
                let field = |f: usize| -> Lanes {
                    std::array::from_fn(|l| modes.get(LANES * c + l).unwrap_or(&inert)[f])
                };
                Chunk {
                    sig: field(0),
                    om: field(1),
                    gv: field(2),
                    gl: field(3),
                    cxu: field(4),
                    cxv: field(5),
                    cyu: field(6),
                    cyv: field(7),
                    ctu: field(8),
                    ctv: field(9),
                    cu: field(10),
                    cv: field(11),
                    block: block_of[c],
                }
            })
            .collect();
        Ok(ModalTrack {
            chunks,
            modes: n,
            delta,
            half_h,
        })
    }

    /// Number of modes (complex pairs and real poles).
    pub fn modes(&self) -> usize {
        self.modes
    }
}

impl TrackDynamics for ModalTrack {
    fn len(&self) -> usize {
        2 * LANES * self.chunks.len()
    }

    #[inline(always)]
    fn outputs_simd<S: F4>(&self, x: &[f64]) -> (f64, f64, f64) {
        let (mut lx, mut ly, mut lt) = (S::splat(0.0), S::splat(0.0), S::splat(0.0));
        for (m, xc) in self.chunks.iter().zip(chunks(x)) {
            let (u, v) = load::<S>(xc);
            lx += S::load(&m.cxu) * u + S::load(&m.cxv) * v;
            ly += S::load(&m.cyu) * u + S::load(&m.cyv) * v;
            lt += S::load(&m.ctu) * u + S::load(&m.ctv) * v;
        }
        (lx.hsum(), ly.hsum(), lt.hsum())
    }

    #[inline(always)]
    fn derivative(&self, x: &[f64], fv: f64, fl: f64, dx: &mut [f64]) {
        type S = wide::f64x4;
        let (fv, fl) = (S::splat(fv), S::splat(fl));
        for ((m, xc), dc) in self.chunks.iter().zip(chunks(x)).zip(chunks_mut(dx)) {
            let (u, v) = load::<S>(xc);
            let c = m.dyn_v::<S>();
            let input = c.gv * fv + c.gl * fl;
            store(dc, c.sig * u - c.om * v + input, c.om * u + c.sig * v);
        }
    }

    fn steady_state(&self, fv: f64, x: &mut [f64]) {
        for (m, xc) in self.chunks.iter().zip(chunks_mut(x)) {
            let (sig, om, gv) = (m.sig, m.om, m.gv);
            let (mut u, mut v) = ([0.0; LANES], [0.0; LANES]);
            for l in 0..LANES {
                // dz/dt = p z + gv f_v = 0.
                let z = -(gv[l] * fv) / Complex64::new(sig[l], om[l]);
                u[l] = z.re;
                v[l] = z.im;
            }
            store(xc, wide::f64x4::from(u), wide::f64x4::from(v));
        }
    }

    fn free_response(&self, x0: &[f64], dt: f64, steps: usize) -> Vec<(f64, f64, f64)> {
        type S = wide::f64x4;
        let step = self.step(dt);
        let mut x = x0.to_vec();
        let mut out = vec![self.outputs(&x)];
        let zero = [[0.0; 4]; 3];
        for _ in 0..steps {
            let mut sums = step.sums::<S>();
            step.advance::<S>(&mut x, 0, step.chunks(), &zero, &mut sums);
            out.push(self.outputs(&x));
        }
        out
    }
}

/// Stage outputs of one RK4 step of the modal track: x_r and y_r at the arguments of stages 1-4
/// (lane k = stage k + 1) and theta_r at stage 1, for the track part that depends on the state at
/// the start of the step only (no stage forces; see [`ModalStep`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageOutputs {
    /// x_r, stages 1-4.
    pub x: [f64; 4],
    /// y_r, stages 1-4.
    pub y: [f64; 4],
    /// theta_r, stage 1.
    pub theta: f64,
}

/// The weighted sums one pass over the modes accumulates: the block-output signals x_rc, y_rc and
/// theta_r (eq. 9), each at the four stage arguments (lane k = stage k + 1).
pub type StepSums<S> = [S; 3];

/// Per chunk, the accumulators of [`StepSums`] before the lane reduction: [signal][stage].
pub type ChunkSums<S> = [[S; 4]; 3];

/// Eq. (9)'s output weights and the input mix of the chunk's block: which of (f_v, f_l, f_t)
/// drives it and which of (x_rc, y_rc, theta_r) it adds to.
const BLOCK_INPUT: [usize; 5] = [0, 1, 2, 1, 2];
const BLOCK_SIGNAL: [usize; 5] = [0, 1, 1, 2, 2];

/// Number of complex output weights per mode kept for the start of a run: x_r and y_r at the four
/// stages, theta_r at stage 1.
const START_SUMS: usize = 9;

/// The four stage forces of one step: f_v and f_l of stages 1-4.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageForces {
    /// f_v, stages 1-4.
    pub fv: [f64; 4],
    /// f_l, stages 1-4.
    pub fl: [f64; 4],
}

/// Per-chunk constants of [`ModalStep`], lane-wise.
#[derive(Debug, Clone, Copy)]
struct StepChunk {
    /// The block's input (0: f_v, 1: f_l, 2: f_t) and output signal (0: x_rc, 1: y_rc,
    /// 2: theta_r).
    input: usize,
    signal: usize,
    /// R(hp), real and imaginary part.
    rr: Lanes,
    ri: Lanes,
    /// G_1..G_4 (hp), real parts; imaginary parts of G_1..G_3 (G_4 = h/6 is real).
    gr: [Lanes; 4],
    gi: [Lanes; 3],
    /// Weights on u and v of z_(n+1) giving the force-free block output at the stage-k argument
    /// of step n+2: Re and -Im of c P_k(hp) R(hp), c the mode's (conjugated) output weight.
    du: [Lanes; 4],
    dv: [Lanes; 4],
}

/// One RK4 step of the modal track at a fixed dt, evaluated in closed form (`docs/model.md`,
/// "Time stepping").
///
/// Every mode obeys dz/dt = p z + e, e = gv f_v + gl f_l, with constant coefficients, so the RK4
/// stage arguments are linear in z_n and the stage inputs e_1..e_4. With a = h p and
/// P_1 = 1, P_2 = 1 + a/2, P_3 = 1 + (a/2) P_2, P_4 = 1 + a P_3:
///
///   Z_k = P_k z_n + h sum_(j<k) Q_kj e_j,  Q_21 = Q_32 = 1/2, Q_31 = a/4, Q_42 = a/2,
///   Q_41 = a^2/4, Q_43 = 1,
///   z_(n+1) = R z_n + sum_k G_k e_k,  R = 1 + a(1 + a(1/2 + a(1/6 + a/24))),
///   G_1 = h/6 (1 + a(1 + a(1/2 + a/4))), G_2 = h/6 (2 + a(1 + a/2)), G_3 = h/6 (2 + a),
///   G_4 = h/6.
///
/// The outputs (eq. 9) y = Re sum w z of stage k are then Y_k(z_n) + sum_(j<k) A_kj f_j with
/// constant 2 x 2 matrices A_kj (outputs x_r, y_r by inputs f_v, f_l), and
/// Y_k(z_(n+1)) = D_k(z_n) + sum_j B_kj f_j with D_k = Re sum w P_k R z. One pass over the modes
/// per step therefore advances z and accumulates D(z_(n+1)), and the pass of a step only needs the
/// previous step's forces: the loop runs it one step behind, split over the four stages, so it
/// overlaps the (scalar, latency-bound) contact evaluations instead of sitting between them.
#[derive(Debug, Clone)]
pub struct ModalStep {
    chunks: Vec<StepChunk>,
    /// Per lane (inert lanes included), for the start of a run: w P_k and w P_k R (w the lane's
    /// conjugated eq. 9 weight) for x_r and y_r at stages 1-4 and theta_r at stage 1.
    start: Vec<([Complex64; START_SUMS], [Complex64; START_SUMS])>,
    /// A_kj: stage k (0-based, 1..=3) from stage j < k; entries [x_r/f_v, x_r/f_l, y_r/f_v,
    /// y_r/f_l] (zero for j >= k).
    a: [[[f64; 4]; 4]; 4],
    /// B_j: the step's stage-j forces into the next step's stage outputs; lane k = stage k.
    bxv: [Lanes; 4],
    bxl: [Lanes; 4],
    byv: [Lanes; 4],
    byl: [Lanes; 4],
    btv: [f64; 4],
    btl: [f64; 4],
    delta: f64,
    half_h: f64,
}

impl ModalTrack {
    /// The closed-form RK4 step of this track for the step `dt` (built once per run).
    pub fn step(&self, dt: f64) -> ModalStep {
        let h = dt;
        let one = Complex64::new(1.0, 0.0);
        let zero = Complex64::new(0.0, 0.0);
        let mut chunks = Vec::with_capacity(self.chunks.len());
        let mut start = Vec::with_capacity(LANES * self.chunks.len());
        let mut a = [[[0.0; 4]; 4]; 4];
        let mut b = [[[0.0; 4]; 4]; 4]; // [x/v, x/l, y/v, y/l][j][k]
        let (mut btv, mut btl) = ([0.0; 4], [0.0; 4]);
        for m in &self.chunks {
            let z = [0.0; LANES];
            let mut sc = StepChunk {
                input: BLOCK_INPUT[m.block],
                signal: BLOCK_SIGNAL[m.block],
                rr: z,
                ri: z,
                gr: [z; 4],
                gi: [z; 3],
                du: [z; 4],
                dv: [z; 4],
            };
            for l in 0..LANES {
                // Stable Horner forms in a = h p (|a| < 3 inside the RK4 stability region).
                let al = h * Complex64::new(m.sig[l], m.om[l]);
                let p2 = one + 0.5 * al;
                let p3 = one + 0.5 * al * p2;
                let p4 = one + al * p3;
                let p = [one, p2, p3, p4];
                let r = one + al * (1.0 + al * (0.5 + al * (1.0 / 6.0 + al / 24.0)));
                let h6 = h / 6.0;
                let g = [
                    h6 * (1.0 + al * (1.0 + al * (0.5 + 0.25 * al))),
                    h6 * (2.0 + al * (1.0 + 0.5 * al)),
                    h6 * (2.0 + al),
                    Complex64::new(h6, 0.0),
                ];
                // Q_kj of Z_k = P_k z_n + h sum_(j<k) Q_kj e_j.
                let mut q = [[zero; 4]; 4];
                q[1][0] = Complex64::new(0.5, 0.0);
                q[2][0] = 0.25 * al;
                q[2][1] = Complex64::new(0.5, 0.0);
                q[3][0] = 0.25 * al * al;
                q[3][1] = 0.5 * al;
                q[3][2] = one;
                sc.rr[l] = r.re;
                sc.ri[l] = r.im;
                // advance() applies the block's input signal; a padding lane has no input
                // (gv = gl = 0) and must stay at zero, as in the ODE (dz/dt = -z).
                let live = if m.gv[l] != 0.0 || m.gl[l] != 0.0 {
                    1.0
                } else {
                    0.0
                };
                for (gr, gk) in sc.gr.iter_mut().zip(&g) {
                    gr[l] = live * gk.re;
                }
                for (gi, gk) in sc.gi.iter_mut().zip(&g) {
                    gi[l] = live * gk.im;
                }
                // Re(w z) = cu u + cv v with w = cu - i cv.
                let wb = Complex64::new(m.cu[l], -m.cv[l]);
                for ((du, dv), pk) in sc.du.iter_mut().zip(&mut sc.dv).zip(&p) {
                    let d = wb * pk * r;
                    du[l] = d.re;
                    dv[l] = -d.im;
                }
                let wx = Complex64::new(m.cxu[l], -m.cxv[l]);
                let wy = Complex64::new(m.cyu[l], -m.cyv[l]);
                let wt = Complex64::new(m.ctu[l], -m.ctv[l]);
                let mut wp = [zero; START_SUMS];
                for k in 0..4 {
                    wp[k] = wx * p[k];
                    wp[4 + k] = wy * p[k];
                }
                wp[8] = wt;
                start.push((wp, wp.map(|v| v * r)));
                let (gv, gl) = (m.gv[l], m.gl[l]);
                for k in 1..4 {
                    for j in 0..k {
                        let (x, y) = ((wx * q[k][j]).re * h, (wy * q[k][j]).re * h);
                        let e = &mut a[k][j];
                        e[0] += x * gv;
                        e[1] += x * gl;
                        e[2] += y * gv;
                        e[3] += y * gl;
                    }
                }
                for j in 0..4 {
                    for k in 0..4 {
                        let (x, y) = ((wp[k] * g[j]).re, (wp[4 + k] * g[j]).re);
                        b[0][j][k] += x * gv;
                        b[1][j][k] += x * gl;
                        b[2][j][k] += y * gv;
                        b[3][j][k] += y * gl;
                    }
                    let t = (wt * g[j]).re;
                    btv[j] += t * gv;
                    btl[j] += t * gl;
                }
            }
            chunks.push(sc);
        }
        ModalStep {
            chunks,
            start,
            a,
            bxv: b[0],
            bxl: b[1],
            byv: b[2],
            byl: b[3],
            btv,
            btl,
            delta: self.delta,
            half_h: self.half_h,
        }
    }
}

impl ModalStep {
    /// Number of chunks (the unit [`ModalStep::advance`] works in).
    pub fn chunks(&self) -> usize {
        self.chunks.len()
    }

    /// The stage outputs of the step from `x` (Y_k(x)) and the force-free stage outputs of the step
    /// after it (D_k(x)), evaluated directly (at the start of a run).
    pub fn start(&self, x: &[f64]) -> (StageOutputs, StageOutputs) {
        let (mut y, mut d) = ([0.0; START_SUMS], [0.0; START_SUMS]);
        for (i, (wp, wpr)) in self.start.iter().enumerate() {
            let (c, l) = (i / LANES, i % LANES);
            let z = Complex64::new(x[2 * LANES * c + l], x[2 * LANES * c + LANES + l]);
            for o in 0..START_SUMS {
                y[o] += (wp[o] * z).re;
                d[o] += (wpr[o] * z).re;
            }
        }
        let unpack = |s: [f64; START_SUMS]| StageOutputs {
            x: [s[0], s[1], s[2], s[3]],
            y: [s[4], s[5], s[6], s[7]],
            theta: s[8],
        };
        (unpack(y), unpack(d))
    }

    /// The block inputs of the four stages: f_v, f_l and f_t = f_v delta + f_l h/2 (eq. 10).
    #[inline(always)]
    pub fn inputs(&self, f: &StageForces) -> [[f64; 4]; 3] {
        let ft = |k: usize| f.fv[k] * self.delta + f.fl[k] * self.half_h;
        [f.fv, f.fl, [ft(0), ft(1), ft(2), ft(3)]]
    }

    /// Zeroed accumulators for [`ModalStep::advance`].
    #[inline(always)]
    pub fn sums<S: F4>(&self) -> ChunkSums<S> {
        [[S::splat(0.0); 4]; 3]
    }

    /// Advance chunks `lo..hi` of the track state `x` by one step under the stage inputs `e`
    /// ([`ModalStep::inputs`]): z <- R z + sum_k G_k e_k, adding the new state's force-free block
    /// outputs of the step after next (c P_k R z) to `sums`.
    #[inline(always)]
    pub fn advance<S: F4>(
        &self,
        x: &mut [f64],
        lo: usize,
        hi: usize,
        e: &[[f64; 4]; 3],
        sums: &mut ChunkSums<S>,
    ) {
        for (m, xc) in self.chunks[lo..hi].iter().zip(&mut chunks_mut(x)[lo..hi]) {
            let (u, v) = load::<S>(xc);
            // (Array `map`s with SIMD closures are not always inlined; spelt out.)
            let ei = &e[m.input];
            let e = [
                S::splat(ei[0]),
                S::splat(ei[1]),
                S::splat(ei[2]),
                S::splat(ei[3]),
            ];
            let (rr, ri) = (S::load(&m.rr), S::load(&m.ri));
            let gu = ((S::load(&m.gr[0]) * e[0] + S::load(&m.gr[1]) * e[1])
                + S::load(&m.gr[2]) * e[2])
                + S::load(&m.gr[3]) * e[3];
            let gw =
                (S::load(&m.gi[0]) * e[0] + S::load(&m.gi[1]) * e[1]) + S::load(&m.gi[2]) * e[2];
            let nu = (rr * u - ri * v) + gu;
            let nv = (ri * u + rr * v) + gw;
            store(xc, nu, nv);
            for (k, s) in sums[m.signal].iter_mut().enumerate() {
                *s += S::load(&m.du[k]) * nu + S::load(&m.dv[k]) * nv;
            }
        }
    }

    /// D(z) (x_r and y_r at the four stages, theta_r at the first) from the accumulated sums.
    #[inline(always)]
    pub fn reduce<S: F4>(&self, sums: &ChunkSums<S>) -> StageOutputs {
        let h = |s: &[S; 4]| S::hsum4(s[0], s[1], s[2], s[3]);
        let (xc, yc, th) = (h(&sums[0]), h(&sums[1]), h(&sums[2]));
        let mut out = StageOutputs::default();
        (xc + S::splat(self.delta) * th).store(&mut out.x); // eq. (9)
        (yc + S::splat(self.half_h) * th).store(&mut out.y);
        let mut t = [0.0; 4];
        th.store(&mut t);
        out.theta = t[0];
        out
    }

    /// Y(z_(n+1)) = D(z_n) + sum_j B_j f_j: the next step's stage outputs from this step's forces.
    #[inline(always)]
    pub fn next<S: F4>(&self, d: &StageOutputs, f: &StageForces) -> StageOutputs {
        let term = |bv: &[Lanes; 4], bl: &[Lanes; 4], j: usize| {
            S::load(&bv[j]) * S::splat(f.fv[j]) + S::load(&bl[j]) * S::splat(f.fl[j])
        };
        let (bx, by) = ((&self.bxv, &self.bxl), (&self.byv, &self.byl));
        let sx = (S::load(&d.x) + (term(bx.0, bx.1, 0) + term(bx.0, bx.1, 1)))
            + (term(bx.0, bx.1, 2) + term(bx.0, bx.1, 3));
        let sy = (S::load(&d.y) + (term(by.0, by.1, 0) + term(by.0, by.1, 1)))
            + (term(by.0, by.1, 2) + term(by.0, by.1, 3));
        let mut out = StageOutputs {
            theta: d.theta,
            ..StageOutputs::default()
        };
        sx.store(&mut out.x);
        sy.store(&mut out.y);
        for j in 0..4 {
            out.theta += self.btv[j] * f.fv[j] + self.btl[j] * f.fl[j];
        }
        out
    }

    /// (x_r, y_r) at the argument of stage `k` (0-based, >= 1): Y_k + sum_(j<k) A_kj f_j, the most
    /// recent force added last (it is the one the caller has just computed).
    #[inline(always)]
    pub fn stage_outputs(&self, k: usize, y: &StageOutputs, f: &StageForces) -> (f64, f64) {
        let (mut xr, mut yr) = (y.x[k], y.y[k]);
        for j in 0..k {
            let a = &self.a[k][j];
            xr += a[0] * f.fv[j] + a[1] * f.fl[j];
            yr += a[2] * f.fv[j] + a[3] * f.fl[j];
        }
        (xr, yr)
    }
}
