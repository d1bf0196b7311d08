//! The scenario: what the rover drives, where and when — the drive mode, the Sun model, the
//! integrator, the timing, and the seed's preset scenarios (docs/dynamics.md).

use super::ground::Plane;
use super::path::{Path, PurePursuit};
use crate::error::{PhysicsError, Range, Result, check, positive};
use crate::solar::{MeanMotion, Moon, Site, SubsolarModel};

/// How the wheels are driven.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Drive {
    /// The seed's operating point: every wheel held at slip λ by its speed servo, and the
    /// body speed held at `speed_m_s` by a drawbar load (as on a traction testbed),
    /// so that the wheels deliver their drawbar pull at that slip.
    Slip {
        /// Commanded slip λ ∈ [0, 0.9] \[-\].
        slip: f64,
        /// Body speed \[m/s\].
        speed_m_s: f64,
    },
    /// A free rover: the wheel speeds follow a commanded body speed through an integral
    /// loop; the slip is whatever balances the forces.
    Speed {
        /// Commanded body speed \[m/s\].
        speed_m_s: f64,
    },
    /// Motors off (free wheels), starting at `initial_speed_m_s`.
    Off {
        /// Initial body speed \[m/s\].
        initial_speed_m_s: f64,
    },
}

impl Drive {
    /// The commanded body speed, or the initial one with the drive off \[m/s\].
    pub fn speed(&self) -> f64 {
        match *self {
            Drive::Slip { speed_m_s, .. } | Drive::Speed { speed_m_s } => speed_m_s,
            Drive::Off { initial_speed_m_s } => initial_speed_m_s,
        }
    }
    pub(super) fn slip(&self) -> f64 {
        match *self {
            Drive::Slip { slip, .. } => slip,
            _ => 0.0,
        }
    }
}

/// The subsolar model used for power obtained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sun {
    /// Meeus ephemeris (dated).
    Ephemeris(Moon),
    /// The seed's mean-motion model.
    MeanMotion(MeanMotion),
}

impl Sun {
    pub(super) fn model(&self) -> &dyn SubsolarModel {
        match self {
            Sun::Ephemeris(m) => m,
            Sun::MeanMotion(m) => m,
        }
    }
}

/// The integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Linearly implicit (Rosenbrock–Euler) step: the contact, servo and drawbar forces are
    /// linearized in the velocities and the sinkage, so that the step stays stable at
    /// dt = 0.05 s despite the stiff contact and the fast wheel spin. Default.
    #[default]
    LinearlyImplicit,
    /// Semi-implicit (symplectic) Euler with the explicit forward dynamics q̈ = H⁻¹(τ − C)
    /// solved by Cholesky. Needs dt ≲ 1e-4 s with the reference rover; a reference for tests.
    SemiImplicit,
}

/// A scenario: what to drive, where and when.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Rover time to simulate \[s\].
    pub duration_s: f64,
    /// Time step \[s\].
    pub dt_s: f64,
    /// Gravity \[m s⁻²\] (lunar 1.625).
    pub gravity_m_s2: f64,
    /// Drive mode.
    pub drive: Drive,
    /// Path to follow; the rover starts at its first point heading along it.
    pub path: Path,
    /// Steering law.
    pub controller: PurePursuit,
    /// Site (for the Sun).
    pub site: Site,
    /// Start instant \[TT s since J2000.0\].
    pub start_tt_s: f64,
    /// Sun model.
    pub sun: Sun,
    /// Daylight available to the mission \[s\] (docs/model.md §5: 14.75 days).
    pub mission_daylight_s: f64,
    /// Initial transient excluded from the summary statistics \[s\].
    pub settle_s: f64,
    /// Interval of the time-series rows \[s\].
    pub output_every_s: f64,
    /// Integrator.
    pub integrator: Integrator,
    /// Whether the run ends early once the rover has stopped for good or a wheel would
    /// leave the map ([`super::Stop`]; default true). False runs the whole duration, as
    /// fixed-length comparisons need: the first stop is still reported, and a wheel off
    /// the map is an error.
    pub stop_early: bool,
}

/// Chang'e-3 landing, 2013-12-14 13:11 UTC, in TT seconds since J2000.0 (Meeus' ΔT of
/// 67 s for 2013): the default start of the seed's scenarios at its site.
pub const CHANGE3_LANDING_TT_S: f64 = 440_298_727.0;

impl Scenario {
    /// One of the seed's scenarios at 44.12° N, 19.51° W: `flat`, `climb-2.2`,
    /// `descend-2.2`, `side-2.2`, `climb-7` (docs/model.md §5–§6), with the ground it runs on.
    ///
    /// The rover drives 30 m due east (+x, as on the synthetic terrain maps and in the design
    /// study's driving states) at 0.05 m/s and slip 0.2 for 600 s, at lunar gravity 1.625
    /// m s⁻², dt = 0.05 s, starting at the Chang'e-3 landing instant. Climbing, the ground
    /// rises to the east; descending, to the west; on the side slope it rises to the rover's
    /// left (north), so that the right (south) side is down and the deck faces the equator.
    pub fn preset(name: &str) -> Result<(Scenario, Plane)> {
        use std::f64::consts::FRAC_PI_2;
        let s = 2.2f64.to_radians();
        let ground = match name {
            "flat" => Plane::flat(),
            "climb-2.2" => Plane::inclined(s, FRAC_PI_2)?,
            "descend-2.2" => Plane::inclined(s, -FRAC_PI_2)?,
            "side-2.2" => Plane::inclined(s, 0.0)?,
            "climb-7" => Plane::inclined(7f64.to_radians(), FRAC_PI_2)?,
            other => {
                return Err(PhysicsError::Inconsistent {
                    field: "preset".into(),
                    reason: format!(
                        "unknown scenario {other:?}; expected one of {}",
                        SCENARIO_PRESETS.join(", ")
                    ),
                });
            }
        };
        let sc = Scenario {
            name: name.into(),
            duration_s: 600.0,
            dt_s: 0.05,
            gravity_m_s2: 1.625,
            drive: Drive::Slip {
                slip: 0.2,
                speed_m_s: 0.05,
            },
            path: Path::straight([0.0, 0.0], 0.0, 30.0)?,
            controller: PurePursuit::default(),
            site: Site::from_degrees(44.12, -19.51)?,
            start_tt_s: CHANGE3_LANDING_TT_S,
            sun: Sun::Ephemeris(Moon::default()),
            mission_daylight_s: 14.75 * 86_400.0,
            settle_s: 20.0,
            output_every_s: 1.0,
            integrator: Integrator::default(),
            stop_early: true,
        };
        Ok((sc, ground))
    }

    /// Replace the duration, time step and output interval where given, keeping the
    /// settling window within the first half of the run.
    pub fn override_timing(&mut self, duration_s: Option<f64>, dt_s: Option<f64>, output_every_s: Option<f64>) {
        if let Some(d) = duration_s {
            self.duration_s = d;
        }
        if let Some(dt) = dt_s {
            self.dt_s = dt;
        }
        if let Some(e) = output_every_s {
            self.output_every_s = e;
        }
        self.settle_s = self.settle_s.min(0.5 * self.duration_s);
    }

    /// Validate the numbers.
    pub fn validate(&self) -> Result<()> {
        positive("duration_s", self.duration_s)?;
        check("dt_s", self.dt_s, Range::OpenClosed(0.0, 0.2))?;
        crate::limits::check_sim_timing("", self.duration_s, self.dt_s, self.output_every_s)?;
        positive("gravity_m_s2", self.gravity_m_s2)?;
        check("settle_s", self.settle_s, Range::ClosedOpen(0.0, self.duration_s))?;
        check(
            "output_every_s",
            self.output_every_s,
            Range::Closed(self.dt_s, f64::INFINITY),
        )?;
        positive("mission_daylight_s", self.mission_daylight_s)?;
        match self.drive {
            Drive::Slip { slip, speed_m_s } => {
                check("slip", slip, Range::Closed(0.0, 0.9))?;
                check("speed_m_s", speed_m_s, Range::OpenClosed(0.0, 2.0))?;
            }
            Drive::Speed { speed_m_s } => {
                check("speed_m_s", speed_m_s, Range::OpenClosed(0.0, 2.0))?;
            }
            Drive::Off { initial_speed_m_s } => {
                check("initial_speed_m_s", initial_speed_m_s, Range::Closed(0.0, 2.0))?;
            }
        }
        self.controller.validate()
    }
}

/// Names accepted by [`Scenario::preset`].
pub const SCENARIO_PRESETS: &[&str] = &["flat", "climb-2.2", "descend-2.2", "side-2.2", "climb-7"];
