//! The rover platform and its driving states for the design study (docs/model.md §5).

use rover_physics::error::{Range, Result, check};
use rover_physics::wheel::{Grousers, WheelGeometry};

/// The rover platform: everything but the wheel design.
///
/// The reference rover of docs/model.md §5 is [`Platform::reference`]; Figure 7 of the seed,
/// which defines it, is not in the text, so its numbers are assumptions, recorded here.
#[derive(Debug, Clone, PartialEq)]
pub struct Platform {
    /// Total mass \[kg\]. Under the `operating-point` formulation, the total with the
    /// initial wheels and their drives: the platform's fixed mass is this less
    /// those, and every other design's rover mass is the fixed mass plus its own.
    pub mass_kg: f64,
    /// Gravity \[m s⁻²\].
    pub gravity_m_s2: f64,
    /// Number of wheels (4: two per side, all driven).
    pub wheel_count: usize,
    /// Distance between front and rear axles \[m\].
    pub wheelbase_m: f64,
    /// Distance between left and right wheel centres \[m\].
    pub track_m: f64,
    /// Height of the centre of mass above the ground \[m\].
    pub com_height_m: f64,
    /// Forward offset of the centre of mass from mid-wheelbase \[m\].
    pub com_forward_m: f64,
    /// Motor and drive-train efficiency η \[-\] of the `seed` formulation.
    pub motor_efficiency: f64,
    /// Avionics power, always on \[W\].
    pub avionics_power_w: f64,
    /// Whether braking wheels return power (false: braking counts as zero, docs/model.md §4).
    pub regenerative_braking: bool,
}

impl Platform {
    /// The reference rover (docs/model.md §5): 20 kg (the testbed's 48 N per wheel is Earth
    /// weight for about 19.6 kg), lunar gravity 1.625 m s⁻², four driven wheels on a rigid
    /// chassis with a passive differential rocker, motor efficiency 0.75 (the `seed`
    /// formulation's drive), avionics 14 W: back-solved from the seed's +1.919 W margin of
    /// its initial wheel, as mean Pobt over the five states 17.05 W − that wheel's motor
    /// power 1.07 W − 1.919 W (with 20 W every margin would be negative).
    /// Assumed here (not in the seed's text): wheelbase 0.40 m and track 0.36 m (a
    /// 20 kg micro-rover, the size class of the seed's survey, Fig. 11), centre of mass
    /// 0.20 m above the ground, centred.
    pub fn reference() -> Platform {
        Platform {
            mass_kg: 20.0,
            gravity_m_s2: 1.625,
            wheel_count: 4,
            wheelbase_m: 0.40,
            track_m: 0.36,
            com_height_m: 0.20,
            com_forward_m: 0.0,
            motor_efficiency: 0.75,
            avionics_power_w: 14.0,
            regenerative_braking: false,
        }
    }

    /// Check the ranges.
    pub fn validate(&self) -> Result<()> {
        check("mass_kg", self.mass_kg, Range::Open(0.0, 1e5))?;
        check("gravity_m_s2", self.gravity_m_s2, Range::Open(0.0, 100.0))?;
        if self.wheel_count != 4 {
            return Err(rover_physics::PhysicsError::OutOfRange {
                field: "wheel_count".into(),
                value: self.wheel_count as f64,
                range: Range::Closed(4.0, 4.0),
            });
        }
        check("wheelbase_m", self.wheelbase_m, Range::Open(0.0, 20.0))?;
        check("track_m", self.track_m, Range::Open(0.0, 20.0))?;
        check("com_height_m", self.com_height_m, Range::Open(0.0, 20.0))?;
        check(
            "com_forward_m",
            self.com_forward_m,
            Range::Open(-0.5 * self.wheelbase_m, 0.5 * self.wheelbase_m),
        )?;
        check("motor_efficiency", self.motor_efficiency, Range::OpenClosed(0.0, 1.0))?;
        check("avionics_power_w", self.avionics_power_w, Range::ClosedOpen(0.0, 1e6))?;
        Ok(())
    }

    /// Weight m g \[N\].
    pub fn weight_n(&self) -> f64 {
        self.mass_kg * self.gravity_m_s2
    }

    /// The platform with another total mass.
    pub fn with_mass(&self, mass_kg: f64) -> Platform {
        Platform {
            mass_kg,
            ..self.clone()
        }
    }

    /// Static normal loads of the four wheels \[N\], in the order front-left, front-right,
    /// rear-left, rear-right, on a plane with longitudinal slope θ (> 0 climbing) and side
    /// slope φ (> 0 right side down).
    ///
    /// The passive differential lets all four wheels touch and makes the loads statically
    /// determinate: the axle loads follow from the pitch moment balance, W cos θ cos φ
    /// shared by the CoM position plus the transfer W sin θ h / L toward the downhill axle;
    /// each axle's load is split left-right by the roll balance, with the transfer
    /// W sin φ h / T toward the downhill side. A load that would be negative (the rover
    /// tipping) is an error.
    pub fn wheel_loads(&self, slope_rad: f64, side_slope_rad: f64) -> Result<[f64; 4]> {
        let w = self.weight_n();
        let normal = w * slope_rad.cos() * side_slope_rad.cos();
        let l = self.wheelbase_m;
        // Front share from the CoM position, minus the uphill transfer when climbing.
        let front = normal * (0.5 + self.com_forward_m / l) - w * slope_rad.sin() * self.com_height_m / l;
        let rear = normal - front;
        let right_share = 0.5 + w * side_slope_rad.sin() * self.com_height_m / (self.track_m * normal);
        let loads = [
            front * (1.0 - right_share),
            front * right_share,
            rear * (1.0 - right_share),
            rear * right_share,
        ];
        if loads.iter().any(|&n| n.is_nan() || n <= 0.0) {
            return Err(rover_physics::PhysicsError::Inconsistent {
                field: "driving state".into(),
                reason: format!(
                    "slope {:.2}° and side slope {:.2}° leave a wheel without load (the rover tips): loads {loads:?} N",
                    slope_rad.to_degrees(),
                    side_slope_rad.to_degrees()
                ),
            });
        }
        Ok(loads)
    }
}

/// A steady driving state: the terrain the rover is on and how it drives.
#[derive(Debug, Clone, PartialEq)]
pub struct DrivingState {
    /// Name in tables (`flat`, `climb-2.2`).
    pub name: String,
    /// Longitudinal slope θ \[rad\], > 0 climbing.
    pub slope_rad: f64,
    /// Side slope φ \[rad\], > 0 with the right side down.
    pub side_slope_rad: f64,
    /// Heading of travel from north, clockwise \[rad\] (sets the panel's attitude).
    pub heading_rad: f64,
    /// Body speed \[m/s\].
    pub speed_m_s: f64,
    /// Commanded wheel slip λ \[-\] of the `seed` formulation.
    pub slip: f64,
    /// A load towed behind the rover, along the slope \[N\] (0: none); the
    /// `operating-point` formulation's traction balance adds it to m g sin θ.
    pub towed_load_n: f64,
}

/// The five driving states of docs/model.md §5 as (name, longitudinal slope \[deg\], side slope
/// \[deg\]); the seed's Fig. 9 is not in the text, so these are an assumption: flat; climb
/// 2.2°; descend 2.2°; 2.2° side slope; climb 7° — the site's average and largest slopes
/// (seed §4.1). On the side slope the right (south) side is down, so the deck faces the
/// equator. Study files state them in degrees; [`DrivingState::seed_states`] in radians.
pub const SEED_STATES_DEG: [(&str, f64, f64); 5] = [
    ("flat", 0.0, 0.0),
    ("climb-2.2", 2.2, 0.0),
    ("descend-2.2", -2.2, 0.0),
    ("side-2.2", 0.0, 2.2),
    ("climb-7", 7.0, 0.0),
];
/// Heading of the seed's states: east \[deg from north, clockwise\].
pub const SEED_HEADING_DEG: f64 = 90.0;
/// Speed of the seed's states \[m/s\] (seed §5.1).
pub const SEED_SPEED_M_S: f64 = 0.05;
/// Commanded slip of the seed's states \[-\] (seed §5.1).
pub const SEED_SLIP: f64 = 0.2;

impl DrivingState {
    /// The five states of [`SEED_STATES_DEG`], heading [`SEED_HEADING_DEG`] at
    /// [`SEED_SPEED_M_S`] and slip [`SEED_SLIP`].
    pub fn seed_states() -> Vec<DrivingState> {
        SEED_STATES_DEG
            .iter()
            .map(|&(name, slope_deg, side_deg)| DrivingState {
                name: name.into(),
                slope_rad: slope_deg.to_radians(),
                side_slope_rad: side_deg.to_radians(),
                heading_rad: SEED_HEADING_DEG.to_radians(),
                speed_m_s: SEED_SPEED_M_S,
                slip: SEED_SLIP,
                towed_load_n: 0.0,
            })
            .collect()
    }

    /// Check the ranges, named by the study file's keys (in degrees where the file is):
    /// slopes within ±45°, heading within ±360°, speed in (0, 2] m/s, slip in [0, 0.9], towed
    /// load in [0, 1e6) N, and a name.
    pub fn validate(&self) -> Result<()> {
        if self.name.trim().is_empty() {
            return Err(rover_physics::PhysicsError::Inconsistent {
                field: "name".into(),
                reason: "every state needs a name".into(),
            });
        }
        let slope = Range::Open(-45.0, 45.0);
        check_deg("slope_deg", self.slope_rad, slope)?;
        check_deg("side_slope_deg", self.side_slope_rad, slope)?;
        check_deg("heading_deg", self.heading_rad, Range::Closed(-360.0, 360.0))?;
        check("speed_m_s", self.speed_m_s, Range::OpenClosed(0.0, 2.0))?;
        check("slip", self.slip, Range::Closed(0.0, 0.9))?;
        check("towed_load_n", self.towed_load_n, Range::ClosedOpen(0.0, 1e6))?;
        Ok(())
    }
}

/// Check an angle held in radians against a range in degrees, the value reported in degrees:
/// the degrees the file wrote, to 1e-9° (the round trip through radians may move the last
/// bits, and so a bound such as 360° written in the file).
fn check_deg(field: &str, rad: f64, range_deg: Range) -> Result<f64> {
    check(field, rounded_degrees(rad), range_deg).map(|_| rad)
}

/// An angle in radians in degrees, rounded to 1e-9° (a huge or non-finite one as it is).
pub(crate) fn rounded_degrees(rad: f64) -> f64 {
    let d = rad.to_degrees();
    if d.abs() < 1e6 { (d * 1e9).round() / 1e9 } else { d }
}

/// A wheel design: the variables of the study.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelDesign {
    /// Rim radius r \[m\].
    pub radius_m: f64,
    /// Width b \[m\].
    pub width_m: f64,
    /// Grousers (count 0: smooth).
    pub grousers: Grousers,
}

impl WheelDesign {
    /// A smooth wheel.
    pub fn smooth(radius_m: f64, width_m: f64) -> WheelDesign {
        WheelDesign {
            radius_m,
            width_m,
            grousers: Grousers::default(),
        }
    }

    /// The validated geometry. Lugs whose total thickness N tg exceeds the circumference
    /// 2π (r + h) would overlap: such a design is rejected here rather than passed to the
    /// wheel model, which would cap the lug area at the whole rim.
    pub fn geometry(&self) -> Result<WheelGeometry> {
        let g = self.grousers;
        let rim = std::f64::consts::TAU * (self.radius_m + g.height_m);
        if g.height_m > 0.0 && f64::from(g.count) * g.thickness_m > rim {
            return Err(rover_physics::PhysicsError::Inconsistent {
                field: "grousers".into(),
                reason: format!(
                    "{} lugs {} m thick need {} m of rim but the circumference is {rim} m: they overlap",
                    g.count,
                    g.thickness_m,
                    f64::from(g.count) * g.thickness_m
                ),
            });
        }
        WheelGeometry::new(self.radius_m, self.width_m, g)
    }

    /// Aspect ratio b/(2r), the seed's constraint variable (eq. 24).
    pub fn aspect_ratio(&self) -> f64 {
        self.width_m / (2.0 * self.radius_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loads_sum_to_the_normal_weight_and_shift_downhill() {
        let p = Platform::reference();
        let flat = p.wheel_loads(0.0, 0.0).unwrap();
        assert!(flat.iter().all(|&n| (n - p.weight_n() / 4.0).abs() < 1e-12));
        let th = 7f64.to_radians();
        let climb = p.wheel_loads(th, 0.0).unwrap();
        assert!((climb.iter().sum::<f64>() - p.weight_n() * th.cos()).abs() < 1e-9);
        assert!(climb[2] > climb[0], "climbing moves load to the rear");
        let side = p.wheel_loads(0.0, 2.2f64.to_radians()).unwrap();
        assert!(
            side[1] > side[0] && side[3] > side[2],
            "right side down loads the right wheels"
        );
        let tall = Platform {
            com_height_m: 0.5,
            ..Platform::reference()
        };
        // Tips when tan θ > (L/2)/h = 0.4, at 21.8°.
        assert!(tall.wheel_loads(21.0f64.to_radians(), 0.0).is_ok());
        assert!(
            tall.wheel_loads(23.0f64.to_radians(), 0.0).is_err(),
            "a steep slope tips the rover"
        );
    }
}
