//! The wheel moving over a finite rail on discrete supports (`docs/discrete.md`, "The moving
//! wheel"): the vertical track as modal superposition of the finite track, with the mode shapes
//! evaluated at the moving contact point (the method of DIFF, Nielsen & Igeland, J. Sound Vib.
//! 187, 1995).
//!
//! The track's modes come from the state-space (first-order) eigenproblem of the finite rail on
//! viscously damped pads and ballast (`wheelrail.discrete`): complex eigenvalues lambda_j and
//! nodal rail displacements and rotations phi_j, normalised phi^T (2 lambda M + C) phi = 1, so that
//! under the contact force f_v(t) at the rail coordinate s(t) = s_0 + V t
//!
//!   dz_j/dt = lambda_j z_j + phi_j(s(t)) f_v(t),    u(s) = sum_j w_j Re(phi_j(s) z_j),
//!
//! with w_j = 2 for a conjugate pair represented once and 1 for a real eigenvalue. The rail
//! displacement of mode j at s is phi_j(s) = N(xi; l_e, phi_e)^T [w_e, theta_e, w_(e+1),
//! theta_(e+1)]_j, N the interdependent Timoshenko shape functions of Friedman & Kosmatka
//! (Computers & Structures 47, 1993, eq. 13), xi = (s - x_e) / l_e: a cubic in xi, which is how it
//! is stored here (four complex monomial coefficients per mode and element on the path).
//!
//! Stepping: RK4 on each mode, in closed form as for the time-invariant modes
//! ([`crate::track::ClosedFormRk4`], `docs/model.md`, "Time stepping"), with the stage inputs
//! e_k = phi_j(s_k) f_k at the stage positions s_1 = s_n, s_2 = s_3 = s_n + V h/2, s_4 = s_(n+1):
//!
//!   z_(n+1) = R z_n + G_1 phi(s_1) f_1 + (G_2 f_2 + G_3 f_3) phi(s_2) + G_4 phi(s_4) f_4,
//!   u_k = Y_k + sum_(i<k) A_ki f_i,  Y_k = sum_j w_j Re(phi_j(s_k) P_kj z_nj),
//!   A_ki = h sum_j w_j Re(Q_kij phi_j(s_k) phi_j(s_i)).
//!
//! One pass over the modes per step advances z and gives the next step's Y_k; the A_ki are
//! quadratic forms of the stage positions in the element's monomials with 4 x 4 matrices
//! sum_j w_j a_j^r c_jp c_jq (r = 0, 1, 2; a = h lambda) built once per element on the path, so
//! the pass is O(modes) and the A_ki O(1) per step (a step whose stages straddle an element
//! boundary, one in ~l_e / (V h), takes them by a direct O(modes) sum instead).
//!
//! The lateral, cross and torsional blocks (LL, LT, TL, TT) stay the model's time-invariant
//! ones ([`crate::track::ModalTrack`] without its vertical block), and eq. (9a) becomes
//! x_r = u(s) + delta theta_r.

use num_complex::Complex64;

use crate::contact::Contact;
use crate::error::{Error, Result};
use crate::integrate::{record_with, simulate_with, validate_input, ObservedRun, RunOptions};
use crate::model::{Dynamics, Model, Operating, Wheel, MECH_STATES};
use crate::observe::Observer;
use crate::record::{Recording, Series};
use crate::simd::F4;
use crate::stability::{rk4_amplification, rk4_limit};
use crate::statistics::Summary;
use crate::step::{accumulate, rk4_update, stage_arg, Flexible, Rigid, WheelPart};
use crate::track::{ModalStep, ModalTrack, StageForces, TrackDynamics, TrackModel};
use crate::wheel::WheelStep;

/// Modes per chunk (the SIMD width).
const LANES: usize = 4;
type Lanes = [f64; LANES];

/// The modal data of a finite rail (vertical), as `DiscreteTrack.state_space_modes()` gives
/// them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RailModes {
    /// lambda_j, rad/s (negative real parts).
    pub lam: Vec<Complex64>,
    /// w_j: 2 for a conjugate pair represented by one of its eigenvalues, +-1 for a real one
    /// (the sign of its normalisation phi^T (2 lambda M + C) phi with phi real).
    pub weight: Vec<f64>,
    /// Nodal rail (w, theta) of each mode: entry `(2 node + dof) * m + j` (m modes).
    pub shapes: Vec<Complex64>,
    /// Rail node coordinates, m, increasing.
    pub node_x: Vec<f64>,
    /// Shear parameter 12 EI / (kappa G A l_e^2) of each element (n_nodes - 1).
    pub element_phi: Vec<f64>,
    /// The static flexibility of the modes not kept, per element on its four DOFs
    /// [w1, theta1, w2, theta2] (n_nodes - 1 blocks, or none): the contact's series flexibility
    /// c(s) = N(xi)^T R_e N(xi), m/N.
    pub residual: Vec<[[f64; 4]; 4]>,
    /// The local flexibility of each element at an interior load point: the deflection under a
    /// unit load of the element clamped at both nodes, sum_k q_k xi^k (k = 0..6; n_nodes - 1
    /// rows, or none), m/N. The nodal solution of the exact-static (interdependent) elements is
    /// exact for the consistent nodal loads N(xi) f; the deflection under a load inside an
    /// element adds this clamped-element part (zero at the nodes).
    pub local: Vec<[f64; 7]>,
}

impl RailModes {
    /// Number of modes.
    pub fn len(&self) -> usize {
        self.lam.len()
    }

    /// Whether there are no modes.
    pub fn is_empty(&self) -> bool {
        self.lam.is_empty()
    }

    /// Validate (errors name `track.modes.<field>`).
    pub fn validate(&self) -> Result<()> {
        let m = self.len();
        let err = |f: &str, r: String| Error::param(format!("track.modes.{f}"), r);
        if m == 0 {
            return Err(err("lam", "must hold at least one mode, got none".into()));
        }
        if let Some((i, l)) = self
            .lam
            .iter()
            .enumerate()
            .find(|(_, l)| !(l.re.is_finite() && l.im.is_finite() && l.re < 0.0))
        {
            return Err(err(
                "lam",
                format!("must be finite with a negative real part (a damped track), got {l} at index {i}"),
            ));
        }
        if self.weight.len() != m {
            return Err(err(
                "weight",
                format!("has {} entries but lam has {m}", self.weight.len()),
            ));
        }
        if let Some((i, w)) = self
            .weight
            .iter()
            .enumerate()
            .find(|(_, w)| !(w.is_finite() && **w != 0.0))
        {
            return Err(err(
                "weight",
                format!("must be finite and non-zero, got {w} at index {i}"),
            ));
        }
        let n = self.node_x.len();
        if n < 2 {
            return Err(err("node_x", format!("needs at least 2 nodes, got {n}")));
        }
        if let Some(i) = (1..n).find(|&i| {
            !(self.node_x[i].is_finite() && self.node_x[i - 1].is_finite())
                || self.node_x[i] <= self.node_x[i - 1]
        }) {
            return Err(err(
                "node_x",
                format!(
                    "must be finite and increasing, got {} after {} at index {i}",
                    self.node_x[i],
                    self.node_x[i - 1]
                ),
            ));
        }
        if self.element_phi.len() != n - 1 {
            return Err(err(
                "element_phi",
                format!(
                    "has {} entries for {} elements",
                    self.element_phi.len(),
                    n - 1
                ),
            ));
        }
        if let Some((i, p)) = self
            .element_phi
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.is_finite() && **p >= 0.0))
        {
            return Err(err(
                "element_phi",
                format!("must be finite and >= 0, got {p} at index {i}"),
            ));
        }
        if !(self.residual.is_empty() || self.residual.len() == n - 1) {
            return Err(err(
                "residual",
                format!("has {} blocks for {} elements", self.residual.len(), n - 1),
            ));
        }
        if let Some(i) = self
            .residual
            .iter()
            .position(|b| b.iter().flatten().any(|v| !v.is_finite()))
        {
            return Err(err(
                "residual",
                format!("must be finite, got a non-finite entry in block {i}"),
            ));
        }
        if !(self.local.is_empty() || self.local.len() == n - 1) {
            return Err(err(
                "local",
                format!("has {} rows for {} elements", self.local.len(), n - 1),
            ));
        }
        if let Some(i) = self
            .local
            .iter()
            .position(|q| q.iter().any(|v| !v.is_finite()))
        {
            return Err(err(
                "local",
                format!("must be finite, got a non-finite entry in row {i}"),
            ));
        }
        if self.shapes.len() != 2 * n * m {
            return Err(err(
                "shapes",
                format!(
                    "has {} entries, expected 2 n_nodes n_modes = {}",
                    self.shapes.len(),
                    2 * n * m
                ),
            ));
        }
        if let Some(i) = self
            .shapes
            .iter()
            .position(|c| !(c.re.is_finite() && c.im.is_finite()))
        {
            return Err(err(
                "shapes",
                format!("must be finite, got {} at entry {i}", self.shapes[i]),
            ));
        }
        Ok(())
    }

    /// Number of elements.
    fn elements(&self) -> usize {
        self.node_x.len() - 1
    }

    /// The element holding `s` (node_x[e] <= s < node_x[e+1], the last element at the rail's
    /// end), searching forward from `from`, and the element coordinate xi.
    #[inline(always)]
    fn locate(&self, s: f64, from: usize) -> (usize, f64) {
        let last = self.elements() - 1;
        let mut e = from.min(last);
        while e < last && s >= self.node_x[e + 1] {
            e += 1;
        }
        while e > 0 && s < self.node_x[e] {
            e -= 1;
        }
        let (x0, x1) = (self.node_x[e], self.node_x[e + 1]);
        (e, (s - x0) / (x1 - x0))
    }

    /// Monomial coefficients (1, xi, xi^2, xi^3) of the interdependent Timoshenko displacement
    /// shape functions N_w of element `e` (Friedman & Kosmatka 1993, eq. 13), per element DOF
    /// [w1, theta1, w2, theta2].
    fn shape_monomials(&self, e: usize) -> [[f64; 4]; 4] {
        let le = self.node_x[e + 1] - self.node_x[e];
        let phi = self.element_phi[e];
        let c = 1.0 / (1.0 + phi);
        [
            [c * (1.0 + phi), -c * phi, -3.0 * c, 2.0 * c],
            [
                0.0,
                c * le * (1.0 + 0.5 * phi),
                -c * le * (2.0 + 0.5 * phi),
                c * le,
            ],
            [0.0, c * phi, 3.0 * c, -2.0 * c],
            [
                0.0,
                -0.5 * c * le * phi,
                -c * le * (1.0 - 0.5 * phi),
                c * le,
            ],
        ]
    }

    /// Mode j's rail displacement in element e as a cubic in xi: four complex coefficients.
    fn poly(&self, n: &[[f64; 4]; 4], e: usize, j: usize) -> [Complex64; 4] {
        let m = self.len();
        let mut c = [Complex64::new(0.0, 0.0); 4];
        for (a, na) in n.iter().enumerate() {
            // DOF a of the element: node e + a/2, dof a%2.
            let d = self.shapes[(2 * e + a) * m + j];
            for (cp, np) in c.iter_mut().zip(na) {
                *cp += d * np;
            }
        }
        c
    }

    /// phi_j(s) for every mode (tests and the start of a run).
    pub fn shape_at(&self, s: f64) -> Vec<Complex64> {
        let (e, xi) = self.locate(s, 0);
        let n = self.shape_monomials(e);
        (0..self.len())
            .map(|j| horner(&self.poly(&n, e, j), xi))
            .collect()
    }

    /// The residual flexibility c(s) = N(xi)^T R_e N(xi) at s, m/N (0 without residual blocks).
    pub fn residual_at(&self, s: f64) -> f64 {
        let (e, xi) = self.locate(s, 0);
        let mut c = 0.0;
        if !self.residual.is_empty() {
            c += residual_poly(&self.shape_monomials(e), &self.residual[e], xi);
        }
        if !self.local.is_empty() {
            c += horner7(&self.local[e], xi);
        }
        c
    }

    /// The static flexibility of the kept modes at s: u / f = -sum_j w_j Re(phi_j(s)^2 / lambda_j),
    /// m/N.
    pub fn static_flexibility(&self, s: f64) -> f64 {
        self.shape_at(s)
            .iter()
            .zip(&self.lam)
            .zip(&self.weight)
            .map(|((p, l), w)| -w * (p * p / l).re)
            .sum()
    }
}

/// The residual block of an element in the monomials: R_mon = N_mon^T R N_mon, so that
/// c(xi) = v^T R_mon v with v = (1, xi, xi^2, xi^3).
fn residual_monomials(n: &[[f64; 4]; 4], r: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut out = [[0.0; 4]; 4];
    for (p, row) in out.iter_mut().enumerate() {
        for (q, o) in row.iter_mut().enumerate() {
            for a in 0..4 {
                for b in 0..4 {
                    *o += n[a][p] * r[a][b] * n[b][q];
                }
            }
        }
    }
    out
}

/// sum_k q_k xi^k, k = 0..6.
#[inline(always)]
fn horner7(q: &[f64; 7], xi: f64) -> f64 {
    q.iter().rev().fold(0.0, |acc, c| acc * xi + c)
}

/// v^T M v with v = (1, xi, xi^2, xi^3).
#[inline(always)]
fn quad(m: &[[f64; 4]; 4], x: f64, y: f64) -> f64 {
    let vx = [1.0, x, x * x, x * x * x];
    let vy = [1.0, y, y * y, y * y * y];
    let mut s = 0.0;
    for (vp, row) in vx.iter().zip(m) {
        let mut t = 0.0;
        for (vq, mpq) in vy.iter().zip(row) {
            t += mpq * vq;
        }
        s += vp * t;
    }
    s
}

fn residual_poly(n: &[[f64; 4]; 4], r: &[[f64; 4]; 4], xi: f64) -> f64 {
    quad(&residual_monomials(n, r), xi, xi)
}

#[inline(always)]
fn horner(c: &[Complex64; 4], xi: f64) -> Complex64 {
    ((c[3] * xi + c[2]) * xi + c[1]) * xi + c[0]
}

/// The contact's path along the rail: s(t) = start + speed t, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Path {
    /// s_0, rail coordinate at t = 0, m.
    pub start: f64,
    /// V, m/s (>= 0; 0 holds the contact at s_0).
    pub speed: f64,
}

/// Constants of a chunk of [`LANES`] modes for the step h.
#[derive(Debug, Clone, Copy, Default)]
#[repr(align(64))]
struct ModeChunk {
    /// R(a), a = h lambda.
    rr: Lanes,
    ri: Lanes,
    /// G_1 (re, im).
    g1r: Lanes,
    g1i: Lanes,
    /// a = h lambda (re, im): G_2, G_3 and P_2..P_4 are formed from it in the pass (a few
    /// multiplies, cheaper than loading them: the pass is bound by the bytes it reads).
    ar: Lanes,
    ai: Lanes,
    /// w, the output weight.
    w: Lanes,
}

/// The monomial coefficients of the rail displacement of [`LANES`] modes in one element:
/// c0 re, c0 im, c1 re, ..., c3 im.
#[derive(Debug, Clone, Copy, Default)]
#[repr(align(64))]
struct ShapeChunk {
    c: [Lanes; 8],
}

/// The position-dependent terms of one step: A_ki and the residual flexibility at each stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct StepTerms {
    /// A_ki, stage k from the force of stage i < k (0-based).
    pub(crate) a: [[f64; 4]; 4],
    /// c(s_k), m/N.
    pub(crate) c: [f64; 4],
}

/// A stage position: element (index into the path's elements) and element coordinate.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Pos {
    e: usize,
    xi: f64,
}

/// The moving vertical track realised for one run (step h, path, number of steps): O(modes)
/// memory per element on the path, built outside the step loop.
pub(crate) struct MovingTrack<'a> {
    modes: &'a RailModes,
    path: Path,
    h: f64,
    nc: usize,
    chunks: Vec<ModeChunk>,
    /// Per element on the path, [`MovingTrack::nc`] shape chunks.
    shapes: Vec<ShapeChunk>,
    /// Per element on the path, M^(r)_pq = sum_j w_j Re(a_j^r c_jp c_jq), r = 0, 1, 2.
    mats: Vec<[[[f64; 4]; 4]; 3]>,
    /// Per element on the path, the residual flexibility in the monomials plus the element's
    /// local flexibility (the residual's v^T R v and sum_k q_k xi^k as one v^T R v; empty: none).
    res: Vec<[[f64; 4]; 4]>,
    /// First element of the path.
    e_lo: usize,
    /// The element cursor (global index) of the pass's first position.
    cursor: usize,
    /// phi at s_(n+1) and s_(n+1) + V h/2 (re, im) per chunk from the last pass (ending step n):
    /// the next pass's shapes at its first two positions, valid for the pass ending step
    /// `cached_for`.
    cache: Vec<[Lanes; 4]>,
    cached_for: usize,
    /// Per mode, for the start of a run and the steps across an element boundary: a = h lambda
    /// and P_k.
    a: Vec<Complex64>,
    p: Vec<[Complex64; 4]>,
}

impl<'a> MovingTrack<'a> {
    /// Realise for the step `h` over `steps` steps (the path must stay on the rail up to
    /// t = (steps + 1) h, which the last pass looks ahead to).
    pub(crate) fn new(modes: &'a RailModes, path: Path, h: f64, steps: usize) -> Result<Self> {
        let m = modes.len();
        let nc = m.div_ceil(LANES);
        let (x_lo, x_hi) = (modes.node_x[0], *modes.node_x.last().expect("2 nodes"));
        let s_end = path.start + path.speed * ((steps + 1) as f64 * h);
        if !(path.start >= x_lo && path.start <= x_hi) {
            return Err(Error::param(
                "position",
                format!(
                    "the contact must start on the rail, [{x_lo}, {x_hi}] m, got {} m",
                    path.start
                ),
            ));
        }
        if s_end.is_nan() || s_end > x_hi {
            return Err(Error::param(
                "speed",
                format!(
                    "the contact runs off the rail: it reaches {s_end} m (start {} m + {} m/s x {} s), \
                     the rail ends at {x_hi} m",
                    path.start,
                    path.speed,
                    (steps + 1) as f64 * h
                ),
            ));
        }
        let (e_lo, _) = modes.locate(path.start, 0);
        let (e_hi, _) = modes.locate(s_end, e_lo);
        let mut chunks = vec![ModeChunk::default(); nc];
        let mut a = Vec::with_capacity(m);
        let mut p = Vec::with_capacity(m);
        for j in 0..nc * LANES {
            let (c, l) = (j / LANES, j % LANES);
            let ch = &mut chunks[c];
            if j >= m {
                // Inert lane: no input (zero shapes), no output (w = 0), decaying.
                ch.rr[l] = 1.0;
                continue;
            }
            let cf = crate::track::ClosedFormRk4::new(h, modes.lam[j]);
            let w = modes.weight[j];
            ch.rr[l] = cf.r.re;
            ch.ri[l] = cf.r.im;
            ch.g1r[l] = cf.g[0].re;
            ch.g1i[l] = cf.g[0].im;
            ch.ar[l] = h * modes.lam[j].re;
            ch.ai[l] = h * modes.lam[j].im;
            ch.w[l] = w;
            a.push(h * modes.lam[j]);
            p.push(cf.p);
        }
        let n_el = e_hi - e_lo + 1;
        let mut shapes = vec![ShapeChunk::default(); n_el * nc];
        let mut mats = vec![[[[0.0; 4]; 4]; 3]; n_el];
        let mut res = Vec::new();
        for (k, e) in (e_lo..=e_hi).enumerate() {
            let n = modes.shape_monomials(e);
            if !(modes.residual.is_empty() && modes.local.is_empty()) {
                let mut r = if modes.residual.is_empty() {
                    [[0.0; 4]; 4]
                } else {
                    residual_monomials(&n, &modes.residual[e])
                };
                if let Some(q) = modes.local.get(e) {
                    // xi^k with k = p + q: k <= 3 in row 0, k > 3 in row 3.
                    for (k, qk) in q.iter().enumerate() {
                        if k <= 3 {
                            r[0][k] += qk;
                        } else {
                            r[3][k - 3] += qk;
                        }
                    }
                }
                res.push(r);
            }
            let mut acc = [[[Complex64::new(0.0, 0.0); 4]; 4]; 3];
            for j in 0..m {
                let c = modes.poly(&n, e, j);
                let sc = &mut shapes[k * nc + j / LANES];
                for (q, cq) in c.iter().enumerate() {
                    sc.c[2 * q][j % LANES] = cq.re;
                    sc.c[2 * q + 1][j % LANES] = cq.im;
                }
                let w = modes.weight[j];
                let ar = [Complex64::new(w, 0.0), w * a[j], w * a[j] * a[j]];
                for (r, wr) in ar.iter().enumerate() {
                    for pp in 0..4 {
                        for qq in 0..4 {
                            acc[r][pp][qq] += wr * c[pp] * c[qq];
                        }
                    }
                }
            }
            for r in 0..3 {
                for pp in 0..4 {
                    for qq in 0..4 {
                        mats[k][r][pp][qq] = acc[r][pp][qq].re;
                    }
                }
            }
        }
        Ok(MovingTrack {
            modes,
            path,
            h,
            nc,
            chunks,
            shapes,
            mats,
            res,
            e_lo,
            cursor: e_lo,
            cache: vec![[[0.0; LANES]; 4]; nc],
            cached_for: usize::MAX,
            a,
            p,
        })
    }

    /// The rail coordinate at half step `k` (t = k h / 2).
    #[inline(always)]
    fn s(&self, half: usize) -> f64 {
        self.path.start + self.path.speed * (half as f64 * (0.5 * self.h))
    }

    /// The five positions of the pass ending step n: s_n, s_n + V h/2, s_(n+1), s_(n+1) + V h/2,
    /// s_(n+2), advancing the cursor to s_n's element.
    #[inline(always)]
    fn positions(&mut self, n: usize) -> [Pos; 5] {
        let mut out = [Pos::default(); 5];
        let mut e = self.cursor;
        for (k, o) in out.iter_mut().enumerate() {
            let (ek, xi) = self.modes.locate(self.s(2 * n + k), e);
            if k == 0 {
                self.cursor = ek;
            }
            e = ek;
            *o = Pos {
                e: ek - self.e_lo,
                xi,
            };
        }
        out
    }

    /// Number of state values: (u, v) of every chunk.
    pub(crate) fn len(&self) -> usize {
        2 * LANES * self.nc
    }

    /// The static equilibrium under f_v = `load` at s_0: z_j = -phi_j(s_0) W / lambda_j; returns
    /// the rail displacement u(s_0) (the modes' and the residual's, c(s_0) W).
    pub(crate) fn steady_state(&self, load: f64, z: &mut [f64]) -> f64 {
        let phi = self.modes.shape_at(self.path.start);
        let mut u = 0.0;
        z.fill(0.0);
        for (j, (p, l)) in phi.iter().zip(&self.modes.lam).enumerate() {
            let zj = -p * load / l;
            let (c, ln) = (j / LANES, j % LANES);
            z[2 * LANES * c + ln] = zj.re;
            z[2 * LANES * c + LANES + ln] = zj.im;
            u += self.modes.weight[j] * (p * zj).re;
        }
        u + self.modes.residual_at(self.path.start) * load
    }

    /// phi_j at a position (from the stored monomials).
    #[inline(always)]
    fn phi(&self, pos: Pos, j: usize) -> Complex64 {
        let sc = &self.shapes[pos.e * self.nc + j / LANES];
        let l = j % LANES;
        let c = std::array::from_fn(|q| Complex64::new(sc.c[2 * q][l], sc.c[2 * q + 1][l]));
        horner(&c, pos.xi)
    }

    /// Y_1..Y_4 of step `n` from the state z_n, directly (the start of a run).
    pub(crate) fn start(&mut self, z: &[f64], n: usize) -> [f64; 4] {
        let pos = self.positions(n);
        let mut y = [0.0; 4];
        for j in 0..self.modes.len() {
            let (c, l) = (j / LANES, j % LANES);
            let zj = Complex64::new(z[2 * LANES * c + l], z[2 * LANES * c + LANES + l]);
            let w = self.modes.weight[j];
            let sp = [pos[0], pos[1], pos[1], pos[2]];
            for k in 0..4 {
                y[k] += w * (self.phi(sp[k], j) * self.p[j][k] * zj).re;
            }
        }
        y
    }

    /// A_ki (stage k from the force of stage i < k; 0-based) of step `n`, and the residual
    /// flexibility c(s_k) at its four stages (zero without residual blocks).
    pub(crate) fn terms(&mut self, n: usize) -> StepTerms {
        let pos = self.positions(n);
        let (p1, pm, p4) = (pos[0], pos[1], pos[2]);
        let h = self.h;
        let mut c = [0.0; 4];
        if !self.res.is_empty() {
            let r = |p: Pos| quad(&self.res[p.e], p.xi, p.xi);
            let cm = r(pm);
            c = [r(p1), cm, cm, r(p4)];
        }
        let mut a = [[0.0; 4]; 4];
        let pair = |r: usize, x: Pos, y: Pos| self.pair(p1.e == p4.e, r, x, y);
        // Q_21 = 1/2, Q_31 = a/4, Q_32 = 1/2, Q_41 = a^2/4, Q_42 = a/2, Q_43 = 1.
        a[1][0] = 0.5 * h * pair(0, pm, p1);
        a[2][0] = 0.25 * h * pair(1, pm, p1);
        a[2][1] = 0.5 * h * pair(0, pm, pm);
        a[3][0] = 0.25 * h * pair(2, p4, p1);
        a[3][1] = 0.5 * h * pair(1, p4, pm);
        a[3][2] = h * pair(0, p4, pm);
        StepTerms { a, c }
    }

    /// sum_j w_j Re(q_r phi_j(x) phi_j(y)) with q_0 = 1, q_1 = a_j, q_2 = a_j^2: from the
    /// element's matrices when x and y lie in one element (`same`), else by a direct sum over
    /// the modes (a step across an element boundary).
    #[inline(always)]
    fn pair(&self, same: bool, r: usize, x: Pos, y: Pos) -> f64 {
        if same {
            return quad(&self.mats[x.e][r], x.xi, y.xi);
        }
        self.pair_direct(r, x, y)
    }

    #[inline(never)]
    fn pair_direct(&self, r: usize, x: Pos, y: Pos) -> f64 {
        let mut s = 0.0;
        for j in 0..self.modes.len() {
            let q = match r {
                0 => Complex64::new(1.0, 0.0),
                1 => self.a[j],
                _ => self.a[j] * self.a[j],
            };
            s += self.modes.weight[j] * (q * self.phi(x, j) * self.phi(y, j)).re;
        }
        s
    }

    /// The pass ending step `n`: z_n -> z_(n+1) under the stage forces `f` (f_v of stages 1-4),
    /// and Y_1..Y_4 of step n + 1 from z_(n+1).
    #[inline(always)]
    pub(crate) fn advance<S: F4>(&mut self, z: &mut [f64], n: usize, f: &[f64; 4]) -> [f64; 4] {
        let pos = self.positions(n);
        let nc = self.nc;
        let cached = self.cached_for == n;
        self.cached_for = n + 1;
        let sh = |k: usize| &self.shapes[pos[k].e * nc..(pos[k].e + 1) * nc];
        let (s0, sm, s1, s1m, s2) = (sh(0), sh(1), sh(2), sh(3), sh(4));
        let x = pos.map(|p| S::splat(p.xi));
        let (f1, f2, f3) = (S::splat(f[0]), S::splat(f[1]), S::splat(f[2]));
        let k1 = S::splat(self.h / 6.0 * f[3]);
        let (one, half, h6) = (S::splat(1.0), S::splat(0.5), S::splat(self.h / 6.0));
        let h6f23 = S::splat(self.h / 6.0 * 2.0 * (f[1] + f[2]));
        let mut y = [S::splat(0.0); 4];
        let ld = S::load;
        #[inline(always)]
        fn eval<S: F4>(c: &ShapeChunk, x: S) -> (S, S) {
            let ld = S::load;
            let re = ld(&c.c[6])
                .mul_add(x, ld(&c.c[4]))
                .mul_add(x, ld(&c.c[2]))
                .mul_add(x, ld(&c.c[0]));
            let im = ld(&c.c[7])
                .mul_add(x, ld(&c.c[5]))
                .mul_add(x, ld(&c.c[3]))
                .mul_add(x, ld(&c.c[1]));
            (re, im)
        }
        for (c, (m, zc)) in self
            .chunks
            .iter()
            .zip(z.as_chunks_mut::<{ 2 * LANES }>().0)
            .enumerate()
        {
            let (zu, zv) = zc.split_at_mut(LANES);
            let zu: &mut Lanes = zu.try_into().expect("LANES");
            let zv: &mut Lanes = zv.try_into().expect("LANES");
            let (zr, zi) = (ld(zu), ld(zv));
            // phi(s_n) and phi(s_n + V h/2): from the previous pass if it ended step n - 1.
            let cc = &mut self.cache[c];
            let ((b0r, b0i), (bmr, bmi)) = if cached {
                ((ld(&cc[0]), ld(&cc[1])), (ld(&cc[2]), ld(&cc[3])))
            } else {
                (eval(&s0[c], x[0]), eval(&sm[c], x[1]))
            };
            let (b1r, b1i) = eval(&s1[c], x[2]);
            // The stage inputs: G_1 f_1 phi(s_1) + (G_2 f_2 + G_3 f_3) phi(s_2) + h/6 f_4 phi(s_4),
            // with G_2 f_2 + G_3 f_3 = h/6 (2 (f_2 + f_3) + a ((1 + a/2) f_2 + f_3))
            // (ClosedFormRk4: G_2 = h/6 (2 + a (1 + a/2)), G_3 = h/6 (2 + a)).
            let (ar, ai) = (ld(&m.ar), ld(&m.ai));
            let (k0r, k0i) = (ld(&m.g1r) * f1, ld(&m.g1i) * f1);
            let (p2r, p2i) = (half.mul_add(ar, one), half * ai); // P_2 = 1 + a/2
            let (ur, ui) = (p2r.mul_add(f2, f3), p2i * f2);
            let kmr = h6.mul_add(ar.mul_add(ur, S::splat(0.0) - ai * ui), h6f23);
            let kmi = h6 * ar.mul_add(ui, ai * ur);
            let inr = k1.mul_add(
                b1r,
                kmr.mul_add(
                    bmr,
                    k0r.mul_add(b0r, (S::splat(0.0) - k0i) * b0i) - kmi * bmi,
                ),
            );
            let ini = k1.mul_add(
                b1i,
                kmr.mul_add(bmi, kmi.mul_add(bmr, k0r.mul_add(b0i, k0i * b0r))),
            );
            let (rr, ri) = (ld(&m.rr), ld(&m.ri));
            let nr = rr.mul_add(zr, inr - ri * zi);
            let ni = ri.mul_add(zr, rr.mul_add(zi, ini));
            nr.store(zu);
            ni.store(zv);
            // The next step's Y_k: w Re(P_k phi(s') z'), P_3 = 1 + (a/2) P_2, P_4 = 1 + a P_3.
            let (har, hai) = (half * ar, half * ai);
            let p3r = har.mul_add(p2r, one) - hai * p2i;
            let p3i = har.mul_add(p2i, hai * p2r);
            let p4r = ar.mul_add(p3r, one) - ai * p3i;
            let p4i = ar.mul_add(p3i, ai * p3r);
            let w = ld(&m.w);
            let (b1mr, b1mi) = eval(&s1m[c], x[3]);
            let (b2r, b2i) = eval(&s2[c], x[4]);
            b1r.store(&mut cc[0]);
            b1i.store(&mut cc[1]);
            b1mr.store(&mut cc[2]);
            b1mi.store(&mut cc[3]);
            let q1r = b1r * nr - b1i * ni;
            y[0] = w.mul_add(q1r, y[0]);
            let qmr = b1mr * nr - b1mi * ni;
            let qmi = b1mr.mul_add(ni, b1mi * nr);
            y[1] = w.mul_add(p2r.mul_add(qmr, S::splat(0.0) - p2i * qmi), y[1]);
            y[2] = w.mul_add(p3r.mul_add(qmr, S::splat(0.0) - p3i * qmi), y[2]);
            let q2r = b2r * nr - b2i * ni;
            let q2i = b2r.mul_add(ni, b2i * nr);
            y[3] = w.mul_add(p4r.mul_add(q2r, S::splat(0.0) - p4i * q2i), y[3]);
        }
        let mut out = [0.0; 4];
        S::hsum4(y[0], y[1], y[2], y[3]).store(&mut out);
        out
    }

    /// The largest |R(h lambda_j)| and its mode (RK4's amplification of each mode).
    fn worst_mode(&self) -> (f64, Complex64) {
        self.modes
            .lam
            .iter()
            .map(|l| (rk4_amplification(l * self.h), *l))
            .fold((0.0, Complex64::new(0.0, 0.0)), |a, b| {
                if b.0 > a.0 {
                    b
                } else {
                    a
                }
            })
    }
}

/// The Hertz approach d with a series flexibility c (kappa = c C_H): the root of
/// h(d) = d + kappa d^(3/2) - d0 = 0 for d0 > 0, i.e. f = C_H d^(3/2) with d = d0 - c f (eq. 7 with
/// the rail's residual deflection c f added to x_r). For kappa > 0, h is increasing and convex on
/// d >= 0 with h(0) < 0 < h(d0), so Newton's method from d0 decreases monotonically to the root
/// without overshooting; the iterate is kept in the bracket regardless (bisection if a step
/// leaves it, which rounding alone could cause). A negative kappa (a residual that stiffens, from
/// rounding of a near-complete mode set) keeps h increasing while 1 + 1.5 kappa sqrt(d) > 0,
/// which holds for any |c| far below the Hertz flexibility; the root is bracketed in [d0, 2 d0].
/// From a guess left of the root the first step overshoots to its right (convexity), and the
/// iteration proceeds from there as from d0.
#[inline(always)]
fn series_approach(d0: f64, kappa: f64, guess: f64) -> f64 {
    let (mut lo, mut hi) = if kappa >= 0.0 {
        (0.0, d0)
    } else {
        (d0, 2.0 * d0)
    };
    // Start from the guess (the approach with the previous stage's force: within a step's change
    // of the root, so that two iterations reach rounding) if it lies in the bracket.
    let mut d = if guess > lo && guess <= hi { guess } else { d0 };
    for _ in 0..60 {
        let sq = d.sqrt();
        let h = d + kappa * d * sq - d0;
        if h > 0.0 {
            hi = d;
        } else {
            lo = d;
        }
        let step = h / (1.0 + 1.5 * kappa * sq);
        let mut next = d - step;
        if !(next >= lo && next <= hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - d).abs() <= 4.0 * f64::EPSILON * d0 {
            return next;
        }
        d = next;
    }
    d
}

/// The coupled model with the vertical track replaced by the moving contact on a finite rail.
#[derive(Debug, Clone)]
pub struct MovingModel {
    /// The wheel, contact and lateral/torsional blocks (a [`Model`] whose track has no vertical
    /// block; `model.track` keeps the full description for the contact's stability check).
    model: Model,
    modes: RailModes,
    start: f64,
    path_speed: f64,
}

impl MovingModel {
    /// Validate and realise: `track` gives the lateral, cross and torsional blocks (its vertical
    /// transfer function is used only for the stability check of the contact), `modes` the
    /// vertical rail, `start` the contact's rail coordinate at t = 0 (m), `path_speed` the speed
    /// at which the contact moves along the rail (m/s; `op.speed`, or 0 to hold it at `start`
    /// while the creep damper still sees `op.speed`).
    pub fn new(
        track: &TrackModel,
        modes: RailModes,
        start: f64,
        path_speed: f64,
        wheel: &Wheel,
        contact: &Contact,
        op: &Operating,
    ) -> Result<MovingModel> {
        modes.validate()?;
        crate::error::finite("position", start)?;
        crate::error::finite("speed", path_speed)?;
        if path_speed < 0.0 {
            return Err(Error::param(
                "speed",
                format!("the contact moves towards +s: must be >= 0, got {path_speed}"),
            ));
        }
        let mut model = Model::new(track, wheel, contact, op)?;
        let lateral = ModalTrack::without_vertical(track, op.offset, 0.5 * contact.head_height)?;
        model.mech = lateral.len();
        model.dynamics = Dynamics::Modal(lateral);
        // Another model now: its own stability limit (see `Model::limit`).
        model.limit = Default::default();
        Ok(MovingModel {
            model,
            modes,
            start,
            path_speed,
        })
    }

    /// The path of the contact.
    pub fn path(&self) -> Path {
        Path {
            start: self.start,
            speed: self.path_speed,
        }
    }

    /// The static equilibrium state of the model part (lateral blocks, wheel, small mass, wheel
    /// modes) and of the rail modes `z`: f_v = W at s_0.
    fn static_state(&self, mv: &MovingTrack<'_>, z: &mut [f64]) -> Vec<f64> {
        let mut x = self.model.static_state();
        let u = mv.steady_state(self.model.load, z);
        x[self.model.mech] += u; // x_w = x_r + d0 with x_r = u(s_0) + delta theta_r
        x
    }

    /// Refuse a dt outside the RK4 stability region: of the contact model on the continuous
    /// track (the small mass on the creep damper and the contact spring, [`Model::check_step`])
    /// and of every rail mode.
    fn check_step(&self, mv: &MovingTrack<'_>, dt: f64) -> Result<()> {
        self.model.check_step(dt)?;
        let (amp, l) = mv.worst_mode();
        if amp > 1.0 {
            let limit = rk4_limit(l);
            return Err(Error::StepTooLarge {
                dt,
                limit,
                advice: 0.5 * limit,
                mode_re: l.re,
                mode_im: l.im,
                what: "a mode of the discrete track; keep fewer modes (a lower fmax)".to_string(),
            });
        }
        Ok(())
    }

    /// Run from static equilibrium at s_0 over `roughness` (sampled at t = i dt).
    pub fn run<O: Observer>(
        &self,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        obs: &mut O,
    ) -> Result<()> {
        validate_input(roughness, dt)?;
        let steps = roughness.len() - 1;
        let mut mv = MovingTrack::new(&self.modes, self.path(), dt, steps)?;
        if opts.check_step {
            self.check_step(&mv, dt)?;
        }
        let Dynamics::Modal(lat) = &self.model.dynamics else {
            unreachable!("the lateral blocks are modal")
        };
        let step = lat.step(dt);
        let wheel = self.model.flex.as_ref().map(|f| f.step(dt));
        let mut z = vec![0.0; mv.len()];
        let mut x = self.static_state(&mv, &mut z);
        self.dispatch(
            &step,
            &mut mv,
            roughness,
            dt,
            opts,
            &mut x,
            &mut z,
            obs,
            wheel.as_ref(),
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn dispatch<O: Observer>(
        &self,
        step: &ModalStep,
        mv: &mut MovingTrack<'_>,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        x: &mut [f64],
        z: &mut [f64],
        obs: &mut O,
        wheel: Option<&WheelStep>,
    ) -> Result<()> {
        #[cfg(target_arch = "x86_64")]
        {
            if !opts.portable_simd
                && std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                // SAFETY: the CPU supports AVX2 and FMA, checked just above.
                return unsafe { self.run_avx2(step, mv, roughness, dt, opts, x, z, obs, wheel) };
            }
        }
        type S = wide::f64x4;
        match wheel {
            None => self.run_with::<O, S, _>(step, mv, roughness, dt, opts, x, z, obs, Rigid),
            Some(w) => {
                let w = Flexible::<S>::new(w);
                self.run_with::<O, S, _>(step, mv, roughness, dt, opts, x, z, obs, w)
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    fn run_avx2<O: Observer>(
        &self,
        step: &ModalStep,
        mv: &mut MovingTrack<'_>,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        x: &mut [f64],
        z: &mut [f64],
        obs: &mut O,
        wheel: Option<&WheelStep>,
    ) -> Result<()> {
        type S = crate::simd::Avx;
        match wheel {
            None => self.run_with::<O, S, _>(step, mv, roughness, dt, opts, x, z, obs, Rigid),
            Some(w) => {
                let w = Flexible::<S>::new(w);
                self.run_with::<O, S, _>(step, mv, roughness, dt, opts, x, z, obs, w)
            }
        }
    }

    /// The step loop: [`Model`]'s modal loop (`integrate.rs`) for the lateral blocks, the wheel
    /// and the small mass, with x_r = u + delta theta_r at each stage, u from the moving rail
    /// modes (Y_k of the step plus A_ki times the earlier stage forces).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn run_with<O: Observer, S: F4, W: WheelPart<S>>(
        &self,
        step: &ModalStep,
        mv: &mut MovingTrack<'_>,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        x: &mut [f64],
        z: &mut [f64],
        obs: &mut O,
        mut w: W,
    ) -> Result<()> {
        let model = &self.model;
        let limit = opts.runaway_factor * model.load;
        let steps = roughness.len() - 1;
        let (h2, h6) = (0.5 * dt, dt / 6.0);
        let (xt, xm) = x.split_at_mut(model.mech);
        let (xm, xq) = xm.split_at_mut(MECH_STATES);
        w.begin(xq);
        let nc = step.chunks();
        let cut = [0, nc / 4, nc / 2, (3 * nc) / 4, nc];
        let (mut y, mut d) = step.start(xt);
        let mut prev = StageForces::default();
        // The rail modes: Y_k and A_ki of the current step.
        let mut yv = mv.start(z, 0);
        let mut av = mv.terms(0);
        let vert = |k: usize, yv: &[f64; 4], av: &StepTerms, f: &StageForces| {
            let mut u = yv[k];
            for (a, fj) in av.a[k].iter().zip(&f.fv).take(k) {
                u += a * fj;
            }
            u
        };
        // The contact at stage k with the residual flexibility c in series (implicit in f_v).
        #[allow(clippy::too_many_arguments)]
        // `fp`: the previous stage's f_v, for the solver's first guess.
        let sample =
            |w: &W, k: usize, xr: f64, yr: f64, th: f64, m: &[f64], r: f64, c: f64, fp: f64| {
                let s = w.sample(model, k, xr, yr, th, m, r);
                if c == 0.0 {
                    return s;
                }
                let d0 = s.xwc - xr - r;
                if d0 <= 0.0 {
                    return s; // no contact: f_v = 0 and the residual carries nothing
                }
                let d = series_approach(d0, c * model.law.ch, d0 - c * fp);
                w.sample(model, k, xr + (d0 - d), yr, th, m, r)
            };
        for i in 0..steps {
            let pass = i > 0;
            let mut sums = step.sums::<S>();
            let e = step.inputs(&prev);
            let mut f = StageForces::default();
            let (r0, r1) = (roughness[i], roughness[i + 1]);
            let rh = 0.5 * (r0 + r1);
            // Stage 1 at (t_i, x): this is sample i.
            let fp = if pass { prev.fv[3] } else { model.load };
            let s1 = sample(&w, 0, y.x[0] + yv[0], y.y[0], y.theta, xm, r0, av.c[0], fp);
            model.guard(&s1, i, dt, limit)?;
            obs.observe(i, &s1);
            (f.fv[0], f.fl[0]) = (s1.fv, s1.fl);
            w.record(0, &s1);
            let k = model.mech_derivative(xm, &s1, model.load);
            let mut accm = k;
            let zm = stage_arg(xm, h2, &k);
            if pass {
                step.advance::<S>(xt, cut[0], cut[1], &e, &mut sums);
                w.advance(xq, 0);
            }
            // Stage 2 at (t_i + dt/2, x + dt/2 k1), the contact at s_i + V dt/2.
            let (xr, yr) = step.stage_outputs(1, &y, &f);
            let s2 = sample(
                &w,
                1,
                xr + vert(1, &yv, &av, &f),
                yr,
                0.0,
                &zm,
                rh,
                av.c[1],
                s1.fv,
            );
            (f.fv[1], f.fl[1]) = (s2.fv, s2.fl);
            w.record(1, &s2);
            let k = model.mech_derivative(&zm, &s2, model.load);
            accumulate(&mut accm, 2.0, &k);
            let zm = stage_arg(xm, h2, &k);
            if pass {
                step.advance::<S>(xt, cut[1], cut[2], &e, &mut sums);
            }
            // Stage 3 at (t_i + dt/2, x + dt/2 k2).
            let (xr, yr) = step.stage_outputs(2, &y, &f);
            let s3 = sample(
                &w,
                2,
                xr + vert(2, &yv, &av, &f),
                yr,
                0.0,
                &zm,
                rh,
                av.c[2],
                s2.fv,
            );
            (f.fv[2], f.fl[2]) = (s3.fv, s3.fl);
            w.record(2, &s3);
            let k = model.mech_derivative(&zm, &s3, model.load);
            accumulate(&mut accm, 2.0, &k);
            let zm = stage_arg(xm, dt, &k);
            if pass {
                step.advance::<S>(xt, cut[2], cut[3], &e, &mut sums);
                w.advance(xq, 1);
            }
            // Stage 4 at (t_i + dt, x + dt k3), the contact at s_(i+1).
            let (xr, yr) = step.stage_outputs(3, &y, &f);
            let s4 = sample(
                &w,
                3,
                xr + vert(3, &yv, &av, &f),
                yr,
                0.0,
                &zm,
                r1,
                av.c[3],
                s3.fv,
            );
            (f.fv[3], f.fl[3]) = (s4.fv, s4.fl);
            w.record(3, &s4);
            let k = model.mech_derivative(&zm, &s4, model.load);
            rk4_update(xm, h6, &accm, &k);
            if pass {
                step.advance::<S>(xt, cut[3], cut[4], &e, &mut sums);
                d = step.reduce(&sums);
            }
            w.end_step(pass);
            y = step.next::<S>(&d, &f);
            prev = f;
            // The rail modes to z_(i+1), with the next step's Y_k and A_ki.
            yv = mv.advance::<S>(z, i, &f.fv);
            av = mv.terms(i + 1);
        }
        if steps > 0 {
            let mut sums = step.sums::<S>();
            step.advance::<S>(xt, 0, nc, &step.inputs(&prev), &mut sums);
            w.end_run(xq);
        }
        let s = sample(
            &w,
            0,
            y.x[0] + yv[0],
            y.y[0],
            y.theta,
            xm,
            roughness[steps],
            av.c[0],
            prev.fv[3],
        );
        model.guard(&s, steps, dt, limit)?;
        if let Some(j) = x.iter().chain(z.iter()).position(|v| !v.is_finite()) {
            return Err(Error::Diverged {
                time: steps as f64 * dt,
                step: steps,
                reason: format!("state {j} is not finite"),
            });
        }
        obs.observe(steps, &s);
        Ok(())
    }

    /// Run and return every output series.
    pub fn simulate(&self, roughness: &[f64], dt: f64, opts: &RunOptions) -> Result<Series> {
        simulate_with(self, roughness, dt, opts)
    }

    /// Run, keeping what `rec` asks for, with the [`Summary`] of the samples `i >= settle`
    /// (as [`Model::record`]).
    pub fn record(
        &self,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        rec: &Recording,
        settle: usize,
    ) -> Result<(Series, Summary)> {
        record_with(self, roughness, dt, opts, rec, settle)
    }
}

impl ObservedRun for MovingModel {
    fn static_load(&self) -> f64 {
        self.model.load
    }

    fn run_observed<O: Observer>(
        &self,
        roughness: &[f64],
        dt: f64,
        opts: &RunOptions,
        obs: &mut O,
    ) -> Result<()> {
        self.run(roughness, dt, opts, obs)
    }
}

#[cfg(test)]
#[path = "moving_tests.rs"]
mod tests;
