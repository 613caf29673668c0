//! What an ensemble keeps of a run beyond its statistics: the outputs analysed in bands
//! ([`BAND_OUTPUTS`], their references) and the series that can be kept in full ([`Channel`]).

use crate::error::{Error, Result};
use crate::model::Sample;

/// The outputs analysed in bands, in the order of [`super::Outcome::band_levels`].
pub const BAND_OUTPUTS: [&str; 4] = [
    "vertical_force",
    "lateral_force",
    "rail_vertical",
    "rail_lateral",
];

/// Reference rms of each of [`BAND_OUTPUTS`]: 1 N for forces, 1e-6 m for displacements.
pub const BAND_REFERENCES: [f64; 4] = [1.0, 1.0, 1e-6, 1e-6];

/// A series that can be kept in full (the names of `wheelrail.SimulationResult`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// r, m.
    Roughness,
    /// f_v, N.
    VerticalForce,
    /// f_l on the rail, N.
    LateralForce,
    /// f'_l on the wheel, N.
    LateralForceWheel,
    /// x_w, m.
    WheelVertical,
    /// x_r at the contact point, m.
    RailVertical,
    /// y_w, m.
    WheelLateral,
    /// y_r at the contact point, m.
    RailLateral,
    /// theta_r, rad.
    RailRotation,
    /// y_m, m.
    SmallMassLateral,
    /// 1.0 where f_v > 0, else 0.0.
    InContact,
    /// The wheel's contact point, vertical (x_w plus the modes), m.
    WheelContactVertical,
    /// The wheel's contact point, lateral (y_w plus the modes), m.
    WheelContactLateral,
}

impl Channel {
    /// Every channel.
    pub const ALL: [Channel; 13] = [
        Channel::Roughness,
        Channel::VerticalForce,
        Channel::LateralForce,
        Channel::LateralForceWheel,
        Channel::WheelVertical,
        Channel::RailVertical,
        Channel::WheelLateral,
        Channel::RailLateral,
        Channel::RailRotation,
        Channel::SmallMassLateral,
        Channel::InContact,
        Channel::WheelContactVertical,
        Channel::WheelContactLateral,
    ];

    /// The series' name (as in `wheelrail.SimulationResult`).
    pub fn name(self) -> &'static str {
        match self {
            Channel::Roughness => "roughness",
            Channel::VerticalForce => "vertical_force",
            Channel::LateralForce => "lateral_force",
            Channel::LateralForceWheel => "lateral_force_wheel",
            Channel::WheelVertical => "wheel_vertical",
            Channel::RailVertical => "rail_vertical",
            Channel::WheelLateral => "wheel_lateral",
            Channel::RailLateral => "rail_lateral",
            Channel::RailRotation => "rail_rotation",
            Channel::SmallMassLateral => "small_mass_lateral",
            Channel::InContact => "in_contact",
            Channel::WheelContactVertical => "wheel_contact_vertical",
            Channel::WheelContactLateral => "wheel_contact_lateral",
        }
    }

    /// The channel called `name`, or an error naming `keep`.
    pub fn from_name(name: &str) -> Result<Channel> {
        Channel::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| {
                let names: Vec<_> = Channel::ALL.iter().map(|c| c.name()).collect();
                Error::param(
                    "keep",
                    format!("unknown series {name:?}; expected some of {names:?}"),
                )
            })
    }

    #[inline(always)]
    pub(super) fn value(self, s: &Sample) -> f64 {
        match self {
            Channel::Roughness => s.r,
            Channel::VerticalForce => s.fv,
            Channel::LateralForce => s.fl,
            Channel::LateralForceWheel => s.flw,
            Channel::WheelVertical => s.xw,
            Channel::RailVertical => s.xr,
            Channel::WheelLateral => s.yw,
            Channel::RailLateral => s.yr,
            Channel::RailRotation => s.theta,
            Channel::SmallMassLateral => s.ym,
            Channel::InContact => f64::from(u8::from(s.fv > 0.0)),
            Channel::WheelContactVertical => s.xwc,
            Channel::WheelContactLateral => s.ywc,
        }
    }
}
