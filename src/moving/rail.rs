//! The data of the moving contact's finite rail: its modes ([`RailModes`], as the Python side's
//! discrete track gives them), their shapes along the rail as cubics per element (Friedman &
//! Kosmatka's interdependent Timoshenko shape functions), the residual flexibility of the modes
//! left out, and the contact's [`Path`].

use num_complex::Complex64;

use crate::error::{Error, Result};

/// Modes per chunk (the SIMD width).
pub(super) const LANES: usize = 4;
pub(super) type Lanes = [f64; LANES];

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
    pub(super) fn elements(&self) -> usize {
        self.node_x.len() - 1
    }

    /// The element holding `s` (node_x[e] <= s < node_x[e+1], the last element at the rail's
    /// end), searching forward from `from`, and the element coordinate xi.
    #[inline(always)]
    pub(super) fn locate(&self, s: f64, from: usize) -> (usize, f64) {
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
    pub(super) fn shape_monomials(&self, e: usize) -> [[f64; 4]; 4] {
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
    pub(super) fn poly(&self, n: &[[f64; 4]; 4], e: usize, j: usize) -> [Complex64; 4] {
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
pub(super) fn residual_monomials(n: &[[f64; 4]; 4], r: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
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
pub(super) fn horner7(q: &[f64; 7], xi: f64) -> f64 {
    q.iter().rev().fold(0.0, |acc, c| acc * xi + c)
}

/// v^T M v with v = (1, xi, xi^2, xi^3).
#[inline(always)]
pub(super) fn quad(m: &[[f64; 4]; 4], x: f64, y: f64) -> f64 {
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

pub(super) fn residual_poly(n: &[[f64; 4]; 4], r: &[[f64; 4]; 4], xi: f64) -> f64 {
    quad(&residual_monomials(n, r), xi, xi)
}

#[inline(always)]
pub(super) fn horner(c: &[Complex64; 4], xi: f64) -> Complex64 {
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

/// Complex numbers from their real and imaginary parts (errors name `track.modes.{name}`).
#[cfg_attr(not(feature = "python"), allow(dead_code))]
pub(crate) fn complex_parts(re: &[f64], im: &[f64], name: &str) -> Result<Vec<Complex64>> {
    if re.len() != im.len() {
        return Err(Error::param(
            format!("track.modes.{name}"),
            "real and imaginary parts differ in length",
        ));
    }
    Ok(re
        .iter()
        .zip(im)
        .map(|(a, b)| Complex64::new(*a, *b))
        .collect())
}

/// [`RailModes::residual`] from its (n_el, 4, 4) entries flattened in C order.
#[cfg_attr(not(feature = "python"), allow(dead_code))]
pub(crate) fn residual_blocks(flat: &[f64]) -> Result<Vec<[[f64; 4]; 4]>> {
    if !flat.len().is_multiple_of(16) {
        return Err(Error::param(
            "track.modes.residual",
            format!("expected 16 entries per element, got {}", flat.len()),
        ));
    }
    Ok(flat
        .chunks_exact(16)
        .map(|b| std::array::from_fn(|i| std::array::from_fn(|j| b[4 * i + j])))
        .collect())
}

/// [`RailModes::local`] from its (n_el, 7) entries flattened in C order.
#[cfg_attr(not(feature = "python"), allow(dead_code))]
pub(crate) fn local_polynomials(flat: &[f64]) -> Result<Vec<[f64; 7]>> {
    if !flat.len().is_multiple_of(7) {
        return Err(Error::param(
            "track.modes.local",
            format!("expected 7 entries per element, got {}", flat.len()),
        ));
    }
    Ok(flat
        .chunks_exact(7)
        .map(|q| std::array::from_fn(|k| q[k]))
        .collect())
}
