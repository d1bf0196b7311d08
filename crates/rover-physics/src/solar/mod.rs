//! Solar power at a site on a planetary body: the Sun's position, panel incidence with the
//! rover's attitude, power, time series and the energy map (seed §2.1 and §5.2.3,
//! docs/model.md §1, `docs/solar.md`).
//!
//! The chain is: a [`SubsolarModel`] gives the subsolar point and the irradiance at an
//! instant; [`sun_at_site`] turns it into the Sun's elevation, azimuth and unit vector in
//! the site's east-north-up frame; a [`Panel`] on a rover with an [`Attitude`] turns that
//! into an incidence angle and a power; [`series`] samples it over time and sums it up.
//!
//! Two subsolar models exist: [`MeanMotion`] (the seed's uniform model) and [`Moon`]
//! (Meeus' ephemeris, UTC in). A body is described by [`BodyConstants`] and the [`Body`]
//! trait, so that another body (Mars: Allison & McEwen 2000) can be added as one more
//! `Body` implementation without changing the geometry, panel or series code.
//!
//! Time is TT in seconds since J2000.0 throughout ([`time`]); the mean-motion model counts
//! from its own epoch, so the seed's `t = 0` can be any instant.

pub mod meeus;
pub mod panel;
pub mod series;
pub mod time;

pub use panel::{Attitude, BodyFrame, Mount, Panel};
pub use series::{MapCell, Sample, Summary, TimeGrid, energy_map, simulate, summarize};
pub use time::{UtcDateTime, parse_duration, parse_utc};

use crate::error::{Range, Result, check};
use std::f64::consts::TAU;

/// Total solar irradiance at 1 AU used with the ephemeris model \[W m⁻²\]
/// (Kopp & Lean 2011, GRL 38 L01706: 1360.8 ± 0.5; IAU 2015 Resolution B3 nominal 1361).
pub const SOLAR_CONSTANT_W_M2: f64 = 1361.0;
/// The seed's solar constant \[W m⁻²\] (seed §2.1: mean of 1322–1413).
pub const SEED_SOLAR_CONSTANT_W_M2: f64 = 1367.0;
/// Mean synodic month \[s\] (29.530589 d; Meeus ch. 49).
pub const SYNODIC_MONTH_S: f64 = 29.530_589 * time::SECONDS_PER_DAY;
/// Period of the seed's declination term \[s\] (346.62 d, the eclipse year: the Sun's
/// return to the lunar node; docs/model.md §1).
pub const SEED_DECLINATION_PERIOD_S: f64 = 346.62 * time::SECONDS_PER_DAY;

/// The subsolar point and the irradiance at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Subsolar {
    /// Longitude of the subsolar point, east positive \[rad\].
    pub longitude_rad: f64,
    /// Latitude of the subsolar point = the Sun's declination δ relative to the body's
    /// equator \[rad\].
    pub latitude_rad: f64,
    /// Irradiance at normal incidence above the surface \[W m⁻²\].
    pub irradiance_w_m2: f64,
    /// Sun–body distance where the model knows it \[m\].
    pub distance_m: Option<f64>,
}

/// Anything that gives the subsolar point at an instant (TT seconds since J2000.0).
pub trait SubsolarModel: Sync {
    /// The subsolar point at `tt_s`.
    fn subsolar(&self, tt_s: f64) -> Subsolar;
    /// The body's mean solar day \[s\] (one synodic month for the Moon).
    fn solar_day_s(&self) -> f64;
    /// Whether the model knows real dates (output in UTC) or only elapsed time.
    fn is_dated(&self) -> bool;
}

/// Constants of a body, for the models that need them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyConstants {
    /// Name.
    pub name: &'static str,
    /// Mean radius \[m\].
    pub mean_radius_m: f64,
    /// Mean solar day \[s\].
    pub solar_day_s: f64,
    /// Obliquity of the equator to the orbit (the amplitude of the subsolar latitude) \[rad\].
    pub obliquity_rad: f64,
    /// Period of the subsolar latitude \[s\].
    pub declination_period_s: f64,
}

/// The Moon: IAU mean radius 1737.4 km, synodic month, I = 1.54242°, eclipse year.
pub const MOON_CONSTANTS: BodyConstants = BodyConstants {
    name: "Moon",
    mean_radius_m: 1_737_400.0,
    solar_day_s: SYNODIC_MONTH_S,
    obliquity_rad: meeus::LUNAR_EQUATOR_INCLINATION_DEG * std::f64::consts::PI / 180.0,
    declination_period_s: SEED_DECLINATION_PERIOD_S,
};

/// A body with a dated ephemeris of its subsolar point.
pub trait Body: SubsolarModel {
    /// The body's constants.
    fn constants(&self) -> &BodyConstants;
}

/// The Moon with Meeus' ephemeris: ch. 47 Moon, ch. 25 Sun, ch. 53 selenographic Sun.
/// The subsolar point is in the Moon's mean-Earth/polar-axis frame as Meeus' libration
/// theory realises it (IAU convention), good to about 0.01–0.02° against DE421 over
/// 2000–2050 (`docs/solar.md`). Irradiance = 1361 W m⁻² · (1 AU / d)².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Moon {
    /// Irradiance at 1 AU \[W m⁻²\].
    pub solar_constant_w_m2: f64,
}

impl Default for Moon {
    fn default() -> Self {
        Self {
            solar_constant_w_m2: SOLAR_CONSTANT_W_M2,
        }
    }
}

impl Moon {
    /// A Moon ephemeris with a given solar constant at 1 AU \[W m⁻²\], in (0, 2000).
    pub fn with_solar_constant(solar_constant_w_m2: f64) -> Result<Self> {
        check("solar_constant_w_m2", solar_constant_w_m2, Range::Open(0.0, 2000.0))?;
        Ok(Self { solar_constant_w_m2 })
    }
}

impl SubsolarModel for Moon {
    fn subsolar(&self, tt_s: f64) -> Subsolar {
        let s = meeus::selenographic_sun(time::jde_from_tt_seconds(tt_s));
        let au = s.distance_m / meeus::AU_M;
        Subsolar {
            longitude_rad: s.libration.longitude_rad(),
            latitude_rad: s.libration.latitude_rad(),
            irradiance_w_m2: self.solar_constant_w_m2 / (au * au),
            distance_m: Some(s.distance_m),
        }
    }

    fn solar_day_s(&self) -> f64 {
        SYNODIC_MONTH_S
    }

    fn is_dated(&self) -> bool {
        true
    }
}

impl Body for Moon {
    fn constants(&self) -> &BodyConstants {
        &MOON_CONSTANTS
    }
}

/// The seed's mean-motion subsolar model (docs/model.md §1, fidelity 1): the subsolar longitude
/// falls uniformly by 2π per solar day and the subsolar latitude is a sinusoid,
///
/// λss(t) = λ0 − 2π (t − t0)/P,  δ(t) = ε sin(2π (t − t0)/Pδ + φδ),
///
/// with P = 29.530589 d, ε = 1.5424°, Pδ = 346.62 d for the Moon, and a constant irradiance
/// (1367 W m⁻² in the seed). Up to about 2° off in longitude against an ephemeris.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanMotion {
    epoch_tt_s: f64,
    subsolar_longitude0_rad: f64,
    solar_day_s: f64,
    obliquity_rad: f64,
    declination_period_s: f64,
    declination_phase_rad: f64,
    irradiance_w_m2: f64,
}

impl MeanMotion {
    /// A mean-motion model for `body` from its constants. `epoch_tt_s` is t0,
    /// `subsolar_longitude0_rad` the subsolar longitude at t0, `declination_phase_rad` φδ and
    /// `irradiance_w_m2` the constant irradiance.
    pub fn for_body(
        body: &BodyConstants,
        epoch_tt_s: f64,
        subsolar_longitude0_rad: f64,
        declination_phase_rad: f64,
        irradiance_w_m2: f64,
    ) -> Result<Self> {
        check("epoch_tt_s", epoch_tt_s, Range::Closed(-1e10, 1e10))?;
        check(
            "subsolar_longitude0_rad",
            subsolar_longitude0_rad,
            Range::Closed(-2.0 * TAU, 2.0 * TAU),
        )?;
        check(
            "declination_phase_rad",
            declination_phase_rad,
            Range::Closed(-2.0 * TAU, 2.0 * TAU),
        )?;
        check("irradiance_w_m2", irradiance_w_m2, Range::Open(0.0, 2000.0))?;
        check("solar_day_s", body.solar_day_s, Range::Open(0.0, f64::INFINITY))?;
        check(
            "declination_period_s",
            body.declination_period_s,
            Range::Open(0.0, f64::INFINITY),
        )?;
        Ok(Self {
            epoch_tt_s,
            subsolar_longitude0_rad,
            solar_day_s: body.solar_day_s,
            obliquity_rad: body.obliquity_rad,
            declination_period_s: body.declination_period_s,
            declination_phase_rad,
            irradiance_w_m2,
        })
    }

    /// The seed's Moon: t0 = 0, ε = 1.5424°, 1367 W m⁻², with the subsolar longitude at t0.
    /// The seed gives no phase; φδ = 0 puts the Sun on the lunar equator at t0.
    pub fn seed_moon(subsolar_longitude0_rad: f64) -> Result<Self> {
        let c = BodyConstants {
            obliquity_rad: 1.5424_f64.to_radians(),
            ..MOON_CONSTANTS
        };
        Self::for_body(&c, 0.0, subsolar_longitude0_rad, 0.0, SEED_SOLAR_CONSTANT_W_M2)
    }

    /// The model's t0 (TT seconds since J2000.0).
    pub fn epoch_tt_s(&self) -> f64 {
        self.epoch_tt_s
    }
}

impl SubsolarModel for MeanMotion {
    fn subsolar(&self, tt_s: f64) -> Subsolar {
        let dt = tt_s - self.epoch_tt_s;
        let lon = self.subsolar_longitude0_rad - TAU * dt / self.solar_day_s;
        let lat = self.obliquity_rad * (TAU * dt / self.declination_period_s + self.declination_phase_rad).sin();
        Subsolar {
            longitude_rad: wrap_pi(lon),
            latitude_rad: lat,
            irradiance_w_m2: self.irradiance_w_m2,
            distance_m: None,
        }
    }

    fn solar_day_s(&self) -> f64 {
        self.solar_day_s
    }

    fn is_dated(&self) -> bool {
        false
    }
}

/// Wrap an angle to (−π, π].
pub fn wrap_pi(x: f64) -> f64 {
    let y = x.rem_euclid(TAU);
    if y > std::f64::consts::PI { y - TAU } else { y }
}

/// A site on the body's surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Site {
    latitude_rad: f64,
    longitude_rad: f64,
}

impl Site {
    /// A site at latitude φ ∈ [−90°, 90°] and longitude ∈ [−360°, 360°] (east positive),
    /// given in degrees (the edge of the program).
    pub fn from_degrees(latitude_deg: f64, longitude_deg: f64) -> Result<Self> {
        check("latitude_deg", latitude_deg, Range::Closed(-90.0, 90.0))?;
        check("longitude_deg", longitude_deg, Range::Closed(-360.0, 360.0))?;
        Ok(Self {
            latitude_rad: latitude_deg.to_radians(),
            longitude_rad: longitude_deg.to_radians(),
        })
    }

    /// Latitude \[rad\].
    pub fn latitude_rad(&self) -> f64 {
        self.latitude_rad
    }

    /// Longitude, east positive \[rad\].
    pub fn longitude_rad(&self) -> f64 {
        self.longitude_rad
    }
}

/// The Sun seen from a site.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunAtSite {
    /// Elevation αs above the local horizontal \[rad\].
    pub elevation_rad: f64,
    /// Azimuth As from north, clockwise (east = π/2), in [0, 2π) \[rad\].
    pub azimuth_rad: f64,
    /// Hour angle ω = site longitude − subsolar longitude, in (−π, π], positive in the
    /// afternoon \[rad\].
    pub hour_angle_rad: f64,
    /// Unit vector to the Sun in the local east-north-up frame.
    pub enu: [f64; 3],
    /// Irradiance at normal incidence \[W m⁻²\].
    pub irradiance_w_m2: f64,
}

/// The Sun's position at a site from the subsolar point (docs/model.md §1):
///
/// ŝ = (−cos δ sin ω, sin δ cos φ − cos δ sin φ cos ω, sin δ sin φ + cos δ cos φ cos ω)
/// in east-north-up, so sin αs = sin δ sin φ + cos δ cos φ cos ω (seed eq. 1) and
/// As = atan2(−cos δ sin ω, sin δ cos φ − cos δ sin φ cos ω) (corrected seed eq. 2).
/// The Sun is treated as infinitely far (the parallax over a lunar radius is 0.0007°).
pub fn sun_at_site(site: &Site, s: &Subsolar) -> SunAtSite {
    let omega = wrap_pi(site.longitude_rad - s.longitude_rad);
    let (sd, cd) = s.latitude_rad.sin_cos();
    let (sp, cp) = site.latitude_rad.sin_cos();
    let (sw, cw) = omega.sin_cos();
    let e = -cd * sw;
    let n = sd * cp - cd * sp * cw;
    let u = (sd * sp + cd * cp * cw).clamp(-1.0, 1.0);
    let az = e.atan2(n).rem_euclid(TAU);
    SunAtSite {
        elevation_rad: u.asin(),
        azimuth_rad: if az >= TAU { 0.0 } else { az },
        hour_angle_rad: omega,
        enu: [e, n, u],
        irradiance_w_m2: s.irradiance_w_m2,
    }
}

#[cfg(test)]
mod tests;
