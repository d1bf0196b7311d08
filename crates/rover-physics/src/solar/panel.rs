//! Solar panel mounts, the rover's attitude and the power a panel collects
//! (docs/model.md §1, seed eqs. 3–4).

use super::SunAtSite;
use crate::error::{PhysicsError, Range, Result, check};

/// The rover's attitude in the site's east-north-up frame, as heading, pitch and roll
/// (applied in that order: yaw about up, pitch about the body's left axis, roll about the
/// body's forward axis).
///
/// - heading ψ: direction of the body's forward axis, from north, clockwise;
/// - pitch θ: nose up positive (driving up a slope);
/// - roll φ: right side down positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attitude {
    roll_rad: f64,
    pitch_rad: f64,
    heading_rad: f64,
}

impl Default for Attitude {
    fn default() -> Self {
        Self {
            roll_rad: 0.0,
            pitch_rad: 0.0,
            heading_rad: 0.0,
        }
    }
}

impl Attitude {
    /// Attitude from degrees: roll and pitch in [−90°, 90°], heading in [−360°, 360°].
    pub fn from_degrees(roll_deg: f64, pitch_deg: f64, heading_deg: f64) -> Result<Self> {
        check("roll_deg", roll_deg, Range::Closed(-90.0, 90.0))?;
        check("pitch_deg", pitch_deg, Range::Closed(-90.0, 90.0))?;
        check("heading_deg", heading_deg, Range::Closed(-360.0, 360.0))?;
        Ok(Self {
            roll_rad: roll_deg.to_radians(),
            pitch_rad: pitch_deg.to_radians(),
            heading_rad: heading_deg.to_radians(),
        })
    }

    /// Roll \[rad\].
    pub fn roll_rad(&self) -> f64 {
        self.roll_rad
    }
    /// Pitch \[rad\].
    pub fn pitch_rad(&self) -> f64 {
        self.pitch_rad
    }
    /// Heading \[rad\].
    pub fn heading_rad(&self) -> f64 {
        self.heading_rad
    }

    /// The body axes in east-north-up.
    pub fn frame(&self) -> BodyFrame {
        let (sh, ch) = self.heading_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        let (sr, cr) = self.roll_rad.sin_cos();
        let f0 = [sh, ch, 0.0];
        let l0 = [-ch, sh, 0.0];
        let u0 = [0.0, 0.0, 1.0];
        // Pitch about the left axis: nose up.
        let f1 = lin(cp, &f0, sp, &u0);
        let u1 = lin(-sp, &f0, cp, &u0);
        // Roll about the forward axis: right side down.
        let l2 = lin(cr, &l0, sr, &u1);
        let u2 = lin(cr, &u1, -sr, &l0);
        BodyFrame {
            forward: f1,
            left: l2,
            up: u2,
        }
    }
}

fn lin(a: f64, x: &[f64; 3], b: f64, y: &[f64; 3]) -> [f64; 3] {
    [a * x[0] + b * y[0], a * x[1] + b * y[1], a * x[2] + b * y[2]]
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// The rover body's unit axes in east-north-up: forward (x), left (y), up (z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyFrame {
    /// Forward axis.
    pub forward: [f64; 3],
    /// Left axis.
    pub left: [f64; 3],
    /// Up axis (the deck normal).
    pub up: [f64; 3],
}

impl BodyFrame {
    /// A body-frame direction given by its tilt from the body's up axis and its azimuth in
    /// the deck plane, from forward, clockwise seen from above (toward the right side).
    pub fn direction(&self, tilt_rad: f64, azimuth_rad: f64) -> [f64; 3] {
        let (st, ct) = tilt_rad.sin_cos();
        let (sa, ca) = azimuth_rad.sin_cos();
        let right = [-self.left[0], -self.left[1], -self.left[2]];
        let h = lin(ca, &self.forward, sa, &right);
        lin(ct, &self.up, st, &h)
    }
}

/// How the panel is mounted on the rover.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mount {
    /// Flat on the deck: the normal is the body's up axis, so it tilts with roll and pitch.
    Horizontal,
    /// Fixed to the body, tilted by `tilt_rad` from the deck normal toward `azimuth_rad`
    /// (from the body's forward axis, clockwise seen from above).
    Fixed {
        /// Tilt from the deck normal \[rad\], [0, π/2].
        tilt_rad: f64,
        /// Azimuth of the tilt in the deck plane \[rad\].
        azimuth_rad: f64,
    },
    /// Tracks the Sun about one axis lying in the deck plane at `axis_azimuth_rad` from the
    /// forward axis (0: the axis runs fore–aft, so the panel follows the Sun east to west
    /// when the rover heads north). Unlimited rotation, no self-shading.
    OneAxis {
        /// Azimuth of the rotation axis in the deck plane \[rad\].
        axis_azimuth_rad: f64,
    },
    /// Points at the Sun (normal incidence whenever the Sun is up).
    TwoAxis,
}

impl Mount {
    /// A fixed mount from degrees: tilt in [0°, 90°], azimuth in [−360°, 360°].
    pub fn fixed_degrees(tilt_deg: f64, azimuth_deg: f64) -> Result<Self> {
        check("tilt_deg", tilt_deg, Range::Closed(0.0, 90.0))?;
        check("azimuth_deg", azimuth_deg, Range::Closed(-360.0, 360.0))?;
        Ok(Mount::Fixed {
            tilt_rad: tilt_deg.to_radians(),
            azimuth_rad: azimuth_deg.to_radians(),
        })
    }

    /// A one-axis tracker from degrees, axis azimuth in [−360°, 360°].
    pub fn one_axis_degrees(axis_azimuth_deg: f64) -> Result<Self> {
        check("axis_azimuth_deg", axis_azimuth_deg, Range::Closed(-360.0, 360.0))?;
        Ok(Mount::OneAxis {
            axis_azimuth_rad: axis_azimuth_deg.to_radians(),
        })
    }

    /// Parse `horizontal`, `tilt:T,AZ` (degrees), `track1`, `track1:AZ` or `track2`.
    pub fn parse(text: &str) -> Result<Self> {
        let t = text.trim().to_ascii_lowercase();
        let bad = |why: &str| PhysicsError::Inconsistent {
            field: "mount".into(),
            reason: format!("'{text}' {why}; use horizontal, tilt:T,AZ (degrees), track1[:AZ] or track2"),
        };
        let num = |s: &str, what: &str| -> Result<f64> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| bad(&format!("has a {what} '{s}' that is not a number")))
        };
        match t.as_str() {
            "horizontal" | "flat" => Ok(Mount::Horizontal),
            "track1" => Ok(Mount::OneAxis { axis_azimuth_rad: 0.0 }),
            "track2" => Ok(Mount::TwoAxis),
            _ => {
                if let Some(rest) = t.strip_prefix("tilt:") {
                    let parts: Vec<&str> = rest.split(',').collect();
                    if parts.len() != 2 {
                        return Err(bad("needs a tilt and an azimuth"));
                    }
                    Mount::fixed_degrees(num(parts[0], "tilt")?, num(parts[1], "azimuth")?)
                } else if let Some(rest) = t.strip_prefix("track1:") {
                    Mount::one_axis_degrees(num(rest, "axis azimuth")?)
                } else {
                    Err(bad("is not a mount"))
                }
            }
        }
    }

    /// The label used in outputs.
    pub fn label(&self) -> String {
        match *self {
            Mount::Horizontal => "horizontal".into(),
            Mount::Fixed { tilt_rad, azimuth_rad } => {
                format!("tilt:{},{}", fmt_deg(tilt_rad), fmt_deg(azimuth_rad))
            }
            Mount::OneAxis { axis_azimuth_rad: 0.0 } => "track1".into(),
            Mount::OneAxis { axis_azimuth_rad } => format!("track1:{}", fmt_deg(axis_azimuth_rad)),
            Mount::TwoAxis => "track2".into(),
        }
    }
}

fn fmt_deg(x: f64) -> String {
    let d = (x.to_degrees() * 1e6).round() / 1e6;
    format!("{d}")
}

/// A solar panel: area, cell efficiency and mount.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Panel {
    area_m2: f64,
    efficiency: f64,
    mount: Mount,
}

/// What a panel sees at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelOutput {
    /// Incidence angle θi between the panel normal and the Sun \[rad\], in [0, π].
    pub incidence_rad: f64,
    /// Electrical power \[W\].
    pub power_w: f64,
}

impl Panel {
    /// A panel of `area_m2` > 0 with cell efficiency ηcell ∈ (0, 1].
    pub fn new(area_m2: f64, efficiency: f64, mount: Mount) -> Result<Self> {
        check(
            "panel_area_m2",
            area_m2,
            Range::OpenClosed(0.0, crate::limits::MAX_PANEL_AREA_M2),
        )?;
        check("efficiency", efficiency, Range::OpenClosed(0.0, 1.0))?;
        Ok(Self {
            area_m2,
            efficiency,
            mount,
        })
    }

    /// Area \[m²\].
    pub fn area_m2(&self) -> f64 {
        self.area_m2
    }
    /// Cell efficiency.
    pub fn efficiency(&self) -> f64 {
        self.efficiency
    }
    /// Mount.
    pub fn mount(&self) -> Mount {
        self.mount
    }

    /// cos θi = n̂ · ŝ for this mount on a body with axes `frame` (docs/model.md §1). For the
    /// one-axis tracker n̂ is the projection of ŝ on the plane normal to the axis â, so
    /// cos θi = √(1 − (â·ŝ)²); for the two-axis tracker cos θi = 1.
    pub fn cos_incidence(&self, frame: &BodyFrame, sun_enu: &[f64; 3]) -> f64 {
        match self.mount {
            Mount::Horizontal => dot(&frame.up, sun_enu),
            Mount::Fixed { tilt_rad, azimuth_rad } => dot(&frame.direction(tilt_rad, azimuth_rad), sun_enu),
            Mount::OneAxis { axis_azimuth_rad } => {
                let a = frame.direction(std::f64::consts::FRAC_PI_2, axis_azimuth_rad);
                let c = dot(&a, sun_enu);
                (1.0 - c * c).max(0.0).sqrt()
            }
            Mount::TwoAxis => 1.0,
        }
    }

    /// Power Pobt = ηcell · G · Scell · max(0, cos θi) (seed eq. 4), and 0 when the Sun is
    /// at or below the local horizon (αs ≤ 0). Terrain shadowing is not modelled.
    pub fn output(&self, frame: &BodyFrame, sun: &SunAtSite) -> PanelOutput {
        let c = self.cos_incidence(frame, &sun.enu).clamp(-1.0, 1.0);
        let power_w = if sun.elevation_rad > 0.0 {
            self.efficiency * sun.irradiance_w_m2 * self.area_m2 * c.max(0.0)
        } else {
            0.0
        };
        PanelOutput {
            incidence_rad: c.acos(),
            power_w,
        }
    }
}
