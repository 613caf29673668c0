//! The wheel/rail contact laws, eq. (7), (8), (11)-(13).
//!
//! Everything is a function of the Hertz approach d = x_w - x_r - r (m, positive in compression):
//! - eq. (7): f_v = C_H d^(3/2) for d > 0, else 0 (loss of contact);
//! - eq. (11): k_T = ratio * k_H with k_H = 1.5 C_H^(2/3) f_v^(1/3) = 1.5 C_H d^(1/2)
//!   (paper: ratio = 1.2, k_T = 1.8 C_H^(2/3) f_v^(1/3));
//! - eq. (13): c = K f_v^(2/3) / V = K C_H^(2/3) d / V with K = E^(1/3) (the paper's simplified
//!   law), or eq. (12) with the Hertz semi-axes of a circular contact, a = b =
//!   (3 f_v R (1 - nu^2) / (2 E))^(1/3), which gives K = E C22 (3 R (1 - nu^2)/(2 E))^(2/3) /
//!   (2 (1 + nu)).
//!
//! The creep damper's force f'_l = c (dy_w/dt - dy_m/dt), eq. (8b), is Kalker's linear law of
//! small creepage. With a friction coefficient mu ([`Contact::friction`]) it saturates at
//! mu f_v by the Shen-Hedrick-Elkins law ([`saturate`]; Shen, Hedrick & Elkins 1983, Proc. 8th
//! IAVSD Symposium, after Vermeulen & Johnson 1964, J. Appl. Mech. 31:338-340), and the lateral
//! contact spring's force f_l, which carries the same tangential force in series, with it
//! ([`ContactLaw::tangential`]); without one (the default here, the paper's model) both are the
//! paper's unbounded linear laws.
//!
//! Written in d, the laws need one square root and no cube roots, and all three vanish together
//! at d = 0, so eq. (8c) (f_l = f'_l = 0 when f_v = 0) holds by construction.

use crate::error::{finite, positive, Error, Result};
use crate::simd::Vector;

/// Which creep damper law, eq. (12) or (13).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CreepLaw {
    /// Eq. (13): c = E^(1/3) f_v^(2/3) / V (the paper's choice).
    #[default]
    Simplified,
    /// Eq. (12) with a = b from Hertz theory for a circular contact of radius `wheel_radius`.
    Hertz,
}

/// Contact parameters (SI). Defaults are the paper's (section 4).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// C_H, N/m^1.5 (default 93.7e9).
    pub hertz_constant: f64,
    /// E of wheel and rail, Pa (default 2.1e11).
    pub youngs_modulus: f64,
    /// nu (default 0.3), used by [`CreepLaw::Hertz`].
    pub poisson_ratio: f64,
    /// h, rail head height, m (default 0.0395): the contact point is h/2 above the head centre.
    pub head_height: f64,
    /// m, the small mass between k_T and c, kg (default 1).
    pub small_mass: f64,
    /// k_T / k_H (default 1.2), eq. (11).
    pub lateral_stiffness_ratio: f64,
    /// Creep law (default eq. 13).
    pub creep_law: CreepLaw,
    /// C22, Kalker's lateral creep coefficient (default 3.7), eq. (12).
    pub creep_coefficient: f64,
    /// Effective contact radius for eq. (12), m (default 0.46, the wheel radius).
    pub wheel_radius: f64,
    /// mu, the friction coefficient that bounds the creep force by mu f_v ([`saturate`]);
    /// `None` (default) is the paper's unbounded linear law, eq. (8b).
    pub friction: Option<f64>,
}

impl Default for Contact {
    fn default() -> Self {
        Contact {
            hertz_constant: 93.7e9,
            youngs_modulus: 2.1e11,
            poisson_ratio: 0.3,
            head_height: 0.0395,
            small_mass: 1.0,
            lateral_stiffness_ratio: 1.2,
            creep_law: CreepLaw::Simplified,
            creep_coefficient: 3.7,
            wheel_radius: 0.46,
            friction: None,
        }
    }
}

impl Contact {
    /// Validate every field (errors name the field as `contact.<name>`).
    pub fn validate(&self) -> Result<()> {
        positive("contact.hertz_constant", self.hertz_constant)?;
        positive("contact.youngs_modulus", self.youngs_modulus)?;
        finite("contact.poisson_ratio", self.poisson_ratio)?;
        if !(self.poisson_ratio > -1.0 && self.poisson_ratio < 0.5) {
            return Err(Error::param(
                "contact.poisson_ratio",
                format!("must lie in (-1, 0.5), got {}", self.poisson_ratio),
            ));
        }
        positive("contact.head_height", self.head_height)?;
        positive("contact.small_mass", self.small_mass)?;
        positive(
            "contact.lateral_stiffness_ratio",
            self.lateral_stiffness_ratio,
        )?;
        positive("contact.creep_coefficient", self.creep_coefficient)?;
        positive("contact.wheel_radius", self.wheel_radius)?;
        if let Some(mu) = self.friction {
            finite("contact.friction", mu)?;
            if !(mu > 0.0 && mu <= 2.0) {
                return Err(Error::param(
                    "contact.friction",
                    format!("must lie in (0, 2], got {mu}"),
                ));
            }
        }
        Ok(())
    }

    /// K in c = K f_v^(2/3) / V, eq. (12) or (13).
    pub fn creep_constant(&self) -> f64 {
        let e = self.youngs_modulus;
        match self.creep_law {
            CreepLaw::Simplified => e.cbrt(),
            CreepLaw::Hertz => {
                let nu = self.poisson_ratio;
                let g = 3.0 * self.wheel_radius * (1.0 - nu * nu) / (2.0 * e);
                e * self.creep_coefficient * g.powf(2.0 / 3.0) / (2.0 * (1.0 + nu))
            }
        }
    }

    /// The laws with their constants folded for speed `speed` (m/s).
    pub fn law(&self, speed: f64) -> ContactLaw {
        let ch = self.hertz_constant;
        ContactLaw {
            ch,
            kt: self.lateral_stiffness_ratio * 1.5 * ch,
            c: self.creep_constant() * ch.powf(2.0 / 3.0) / speed,
            friction: self.friction,
        }
    }
}

/// The contact laws in the Hertz approach d, with constants folded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    /// C_H: f_v = ch d^(3/2).
    pub ch: f64,
    /// k_T = kt d^(1/2).
    pub kt: f64,
    /// c = c d.
    pub c: f64,
    /// mu: the creep force saturates at mu f_v ([`saturate`]); `None`: the linear law.
    pub friction: Option<f64>,
}

/// The contact state at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactForces {
    /// f_v, N, eq. (7).
    pub fv: f64,
    /// k_T, N/m, eq. (11).
    pub kt: f64,
    /// c, N s/m, eq. (12)/(13).
    pub c: f64,
}

impl ContactLaw {
    /// f_v, k_T and c at approach `d` (all zero when d <= 0: loss of contact, eq. 7b, 8c).
    #[inline(always)]
    pub fn eval(&self, d: f64) -> ContactForces {
        if d > 0.0 {
            let sq = d.sqrt();
            ContactForces {
                fv: self.ch * d * sq,
                kt: self.kt * sq,
                c: self.c * d,
            }
        } else {
            ContactForces::default()
        }
    }

    /// The tangential forces of eq. (8a-b) from the contact state `cf`, the lateral contact
    /// spring's extension `dy` = y_m - y_r and the creep damper's velocity `dv` = dy_w/dt -
    /// dy_m/dt (of the wheel's contact point): (f_l, f'_l), the spring's force on the rail and
    /// the damper's on the wheel.
    ///
    /// Without a friction coefficient, the paper's linear laws f_l = k_T dy, f'_l = c dv
    /// (exactly their old arithmetic). With one, both are saturated at mu f_v by [`saturate`]:
    /// the creep force F(c dv) (the Shen-Hedrick-Elkins law), and the spring's force with it,
    /// since the spring and the damper carry one tangential force in series (f_l = f'_l as the
    /// small mass m -> 0, eq. 8d): a spring force beyond the creep force's bound could only be
    /// the small mass's inertia, and with the damper saturated (its local damping gone) the
    /// small-mass mode would ring, putting several times mu f_v on the rail as f_v falls.
    ///
    /// The one evaluation of the tangential forces: the scalar loops (rigid and flexible wheel,
    /// the moving contact through them) call this, the batched lanes
    /// [`ContactLaw::tangential_lanes`], the same function on lanes.
    #[inline(always)]
    pub fn tangential(&self, cf: &ContactForces, dy: f64, dv: f64) -> (f64, f64) {
        self.tangential_lanes::<f64, 1>(cf.fv, cf.kt, cf.c, dy, dv)
    }

    /// [`ContactLaw::tangential`] lane-wise (f64 is one lane). The branch on the friction
    /// coefficient is the same in every stage of a run (loop-invariant, perfectly predicted),
    /// and its unbounded side is the old arithmetic.
    #[inline(always)]
    pub(crate) fn tangential_lanes<S: Vector<N>, const N: usize>(
        &self,
        fv: S,
        kt: S,
        c: S,
        dy: S,
        dv: S,
    ) -> (S, S) {
        let (spring, creep) = (kt * dy, c * dv);
        match self.friction {
            None => (spring, creep),
            Some(mu) => {
                let cap = S::splat(mu) * fv;
                (saturate(spring, cap), saturate(creep, cap))
            }
        }
    }

    /// The approach at which f_v = `load` (static equilibrium): d0 = (W / C_H)^(2/3).
    pub fn static_approach(&self, load: f64) -> f64 {
        (load / self.ch).powf(2.0 / 3.0)
    }
}

/// The Shen-Hedrick-Elkins saturation of a creep force (Shen, Hedrick & Elkins 1983, Proc. 8th
/// IAVSD Symposium; the cubic of Vermeulen & Johnson 1964, J. Appl. Mech. 31:338-340): with
/// the linear (Kalker) force `flin` and the bound `cap` = mu f_v, u = |flin| / cap,
///
/// F = flin (1 - u/3 + u^2/27) for u < 3,  F = cap sign(flin) for u >= 3,
///
/// i.e. |F| = cap [1 - (1 - u/3)^3] up to u = 3. F = flin at small u (the linear law), |F| <=
/// cap, and F is C^2 in flin (dF/dflin = (1 - u/3)^2 and its derivative vanish at u = 3; the
/// third derivative jumps there). F = 0 where cap = 0 (no contact, eq. 8c), with no division by
/// zero reaching the result (the quotients there are blended away).
///
/// The local damping dF/d(c v) = (1 - u/3)^2 <= 1, so the saturated law's damping never exceeds
/// c, and the RK4 stability limit of the small-mass mode computed with c
/// ([`crate::stability`], [`Model::check_step`](crate::model::Model::check_step)) stays valid.
///
/// Every operation is a single IEEE operation lane by lane (no fused multiply-add), so one lane
/// of a vector gives the bits of the scalar call.
#[inline(always)]
pub(crate) fn saturate<S: Vector<N>, const N: usize>(flin: S, cap: S) -> S {
    let zero = S::splat(0.0);
    let a = flin.abs();
    let u = a.div(cap);
    // 1 - u/3 + u^2/27 by Horner.
    let g = (u * S::splat(1.0 / 27.0) - S::splat(1.0 / 3.0)) * u + S::splat(1.0);
    // u >= 3: F = cap sign(flin) (flin != 0 there).
    let sat = flin.gt(zero).select(cap, zero - cap);
    let f = u.lt(S::splat(3.0)).select(flin * g, sat);
    cap.gt(zero).select(f, zero)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    #[test]
    fn laws_match_the_papers_formulas() {
        let c = Contact::default();
        let v = 140.0 / 3.6;
        let law = c.law(v);
        for fv in [1e3, 5e4, 1e5, 3e5] {
            let d = law.static_approach(fv);
            let f = law.eval(d);
            // Written through d^(1/2) instead of cube roots: equal to rounding (a few ulp).
            assert!(rel(f.fv, fv) < 1e-14);
            let kt = 1.8 * c.hertz_constant.powf(2.0 / 3.0) * fv.cbrt(); // eq. (11)
            assert!(rel(f.kt, kt) < 1e-14);
            let cc = c.youngs_modulus.cbrt() * fv.powf(2.0 / 3.0) / v; // eq. (13)
            assert!(rel(f.c, cc) < 1e-14);
            // k_H = df_v/dd = 1.5 C_H^(2/3) f_v^(1/3): check the 1.2 k_H of eq. (11) against a
            // central difference (truncation error ~ (h/d)^2 ~ 1e-12).
            let h = 1e-6 * d;
            let kh = (law.eval(d + h).fv - law.eval(d - h).fv) / (2.0 * h);
            assert!(rel(f.kt, 1.2 * kh) < 1e-8);
        }
    }

    #[test]
    fn loss_of_contact_zeroes_everything() {
        let law = Contact::default().law(38.9);
        for d in [0.0, -1e-9, -1e-3] {
            assert_eq!(law.eval(d), ContactForces::default());
        }
        // And continuously so: just inside contact everything is tiny.
        let f = law.eval(1e-15);
        assert!(f.fv < 1e-11 && f.kt < 1e4 && f.c < 1e-3);
    }

    #[test]
    fn hertz_creep_law_is_close_to_the_simplified_one() {
        // Eq. (13) is eq. (12) simplified with a = b, nu = 0.3, C22 = 3.7, r_w = 0.46 m: the
        // exact eq. (12) constant is 1.044 E^(1/3) (docs/model.md derives it).
        let c = Contact {
            creep_law: CreepLaw::Hertz,
            ..Contact::default()
        };
        let ratio = c.creep_constant() / c.youngs_modulus.cbrt();
        assert!((ratio - 1.0436).abs() < 5e-4, "{ratio}");
    }

    /// The Shen-Hedrick-Elkins law as written in the source: |F| = cap [1 - (1 - u/3)^3] for
    /// u < 3, cap beyond, with the sign of the linear force.
    fn she(flin: f64, cap: f64) -> f64 {
        let u = flin.abs() / cap;
        let m = if u < 3.0 {
            cap * (1.0 - (1.0 - u / 3.0).powi(3))
        } else {
            cap
        };
        m.copysign(flin)
    }

    #[test]
    fn saturation_is_the_shen_hedrick_elkins_law() {
        let cap = 3.0e4; // mu f_v = 0.3 x 100 kN
        for u in [
            1e-6, 1e-3, 0.1, 0.5, 1.0, 2.0, 2.9, 2.999999, 3.0, 3.5, 10.0, 1e6,
        ] {
            for sign in [1.0, -1.0] {
                let flin = sign * u * cap;
                let f = saturate::<f64, 1>(flin, cap);
                assert!(
                    (f - she(flin, cap)).abs() <= 4.0 * f64::EPSILON * cap,
                    "u = {u}: {f} vs {}",
                    she(flin, cap)
                );
                assert!(f.abs() <= cap * (1.0 + 4.0 * f64::EPSILON), "u = {u}");
                assert_eq!(f.signum(), sign);
                // The linear law at small creepage: F = F_lin (1 - u/3 + ...).
                if u <= 1e-3 {
                    assert!((f / flin - 1.0).abs() <= 0.34 * u + 1e-15, "u = {u}");
                }
            }
        }
        // Monotone in the linear force.
        let mut prev = 0.0;
        for k in 0..1000 {
            let f = saturate::<f64, 1>(k as f64 * 1e-2 * cap, cap);
            assert!(f >= prev - 4.0 * f64::EPSILON * cap, "{k}");
            prev = f;
        }
    }

    #[test]
    fn saturation_is_continuous_with_its_slope_at_u_3() {
        let cap = 1.0;
        let f = |u: f64| saturate::<f64, 1>(u * cap, cap);
        let h = 1e-6;
        let (below, above) = (f(3.0 - h), f(3.0 + h));
        assert!((below - cap).abs() < 1e-12 && (above - cap).abs() < 1e-15);
        // dF/du = cap (1 - u/3)^2: zero at u = 3 from both sides, ~h^2 / 9 just below.
        let slope_below = (f(3.0 - h) - f(3.0 - 2.0 * h)) / h;
        let slope_above = (f(3.0 + 2.0 * h) - f(3.0 + h)) / h;
        assert!(
            slope_below.abs() < 1e-10 && slope_above == 0.0,
            "{slope_below} {slope_above}"
        );
        // Away from u = 3 the slope is (1 - u/3)^2 (central difference).
        for u in [0.0f64, 0.5, 1.5, 2.5] {
            let u = u + 1e-3;
            let d = (f(u + h) - f(u - h)) / (2.0 * h);
            assert!((d - (1.0 - u / 3.0).powi(2)).abs() < 1e-8, "u = {u}: {d}");
        }
    }

    #[test]
    fn saturation_vanishes_without_contact() {
        // f_v = 0 (eq. 8c): zero, not NaN, whatever the linear force.
        for flin in [0.0, -0.0, 1.0, -1e6] {
            let f = saturate::<f64, 1>(flin, 0.0);
            assert_eq!(f, 0.0, "{flin}");
        }
        let law = Contact {
            friction: Some(0.3),
            ..Contact::default()
        }
        .law(38.9);
        for d in [0.0, -1e-6] {
            let cf = law.eval(d);
            let (fl, flw) = law.tangential(&cf, 1e-3, 1.0);
            assert_eq!((fl.to_bits(), flw.to_bits()), (0, 0));
        }
        // In contact both are bounded by mu f_v.
        let cf = law.eval(1e-4);
        let (fl, flw) = law.tangential(&cf, 1.0, 1e3);
        assert!(fl == 0.3 * cf.fv && flw == 0.3 * cf.fv);
        // No friction coefficient: exactly the linear laws k_T dy and c v.
        let lin = Contact::default().law(38.9);
        let cf = lin.eval(1e-4);
        for v in [1e-3, -0.7, 5.0] {
            let (fl, flw) = lin.tangential(&cf, 1e-3 * v, v);
            assert_eq!(fl.to_bits(), (cf.kt * (1e-3 * v)).to_bits());
            assert_eq!(flw.to_bits(), (cf.c * v).to_bits());
        }
    }

    #[test]
    fn validation_names_the_field() {
        let c = Contact {
            small_mass: 0.0,
            ..Contact::default()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("contact.small_mass"));
        let c = Contact {
            hertz_constant: f64::NAN,
            ..Contact::default()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("contact.hertz_constant"));
        let c = Contact {
            poisson_ratio: 0.7,
            ..Contact::default()
        };
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("contact.poisson_ratio"));
        for mu in [0.0, -0.1, 2.5, f64::NAN, f64::INFINITY] {
            let c = Contact {
                friction: Some(mu),
                ..Contact::default()
            };
            assert!(
                c.validate()
                    .unwrap_err()
                    .to_string()
                    .contains("contact.friction"),
                "{mu}"
            );
        }
        for mu in [None, Some(0.3), Some(2.0)] {
            let c = Contact {
                friction: mu,
                ..Contact::default()
            };
            assert!(c.validate().is_ok());
        }
    }
}
