//! Calibration of the wheel–soil model to single-wheel test data (seed §5.2.2, docs/model.md §6).
//!
//! The seed finds that its model overpredicts drawbar pull and torque against its testbed and
//! names calibration as the remedy. Here chosen parameters of the soil and of the contact
//! model are fitted by Levenberg–Marquardt to measured sinkage, drawbar pull and torque at
//! known wheel geometry, load and slip. Each measurement is one residual,
//! wq (model − measured)/sq, where sq is the root-mean-square of the measured values of that
//! quantity (so that millimetres of sinkage and newtons of pull weigh alike) and wq the
//! user's weight. Jacobians are by forward differences on the model (each model value is one
//! load-equilibrium solve). Standard errors come from the Jacobian at the solution (see
//! [`crate::fit`]).
//!
//! Calibration must not overfit silently: it refuses more parameters than measurements
//! (one degree of freedom at least), reports the degrees of freedom, and warns when the
//! Jacobian is near-singular (a parameter the data barely determine); a singular Jacobian is
//! an error naming the parameters.

use crate::error::{DesignError, Result};
use crate::fit::FitReport;
use crate::fit::lm::{Model, Param, Transform, fit};
use nalgebra::{DMatrix, SymmetricEigen};
use rover_physics::soil::{PressureSinkage, Soil, SoilParams};
use rover_physics::wheel::{ContactParams, Grousers, Interface, LugModel, WheelGeometry, WheelTerrain};

/// Which depth a measured sinkage is: of the lug tips (the deepest point) or of the rim
/// between the lugs. The same on a smooth wheel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SinkageKind {
    /// The deepest point of the wheel, the lug tips on a lugged wheel.
    #[default]
    Tip,
    /// The rim between the lugs (the travel of a lugged wheel from its rim resting on the
    /// surface), hs − h.
    Rim,
}

impl SinkageKind {
    /// Parse `tip` or `rim`.
    pub fn parse(s: &str) -> Option<SinkageKind> {
        match s.trim() {
            "tip" => Some(SinkageKind::Tip),
            "rim" => Some(SinkageKind::Rim),
            _ => None,
        }
    }
    /// `tip` or `rim`.
    pub fn name(self) -> &'static str {
        match self {
            SinkageKind::Tip => "tip",
            SinkageKind::Rim => "rim",
        }
    }
}

/// One single-wheel test: the wheel, the operating point and what was measured.
#[derive(Debug, Clone, PartialEq)]
pub struct TestPoint {
    /// Rim radius \[m\].
    pub radius_m: f64,
    /// Width \[m\].
    pub width_m: f64,
    /// Grouser count.
    pub grousers: u32,
    /// Grouser height \[m\].
    pub grouser_height_m: f64,
    /// Normal load \[N\].
    pub load_n: f64,
    /// Slip ratio \[-\].
    pub slip: f64,
    /// Measured sinkage \[m\].
    pub sinkage_m: Option<f64>,
    /// Measured drawbar pull \[N\].
    pub drawbar_pull_n: Option<f64>,
    /// Measured driving torque \[N m\].
    pub torque_nm: Option<f64>,
    /// Grouser thickness of this wheel \[m\], where the data give it; else the
    /// calibration's [`Calibration::grouser_thickness_m`].
    pub grouser_thickness_m: Option<f64>,
    /// Which sinkage was measured.
    pub sinkage_kind: SinkageKind,
    /// The test group (a wheel, a soil preparation) for leave-one-group-out validation;
    /// empty: grouped by wheel geometry.
    pub group: String,
}

impl TestPoint {
    /// A test without the optional fields: tip sinkage, no thickness, no group.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        radius_m: f64,
        width_m: f64,
        grousers: u32,
        grouser_height_m: f64,
        load_n: f64,
        slip: f64,
        sinkage_m: Option<f64>,
        drawbar_pull_n: Option<f64>,
        torque_nm: Option<f64>,
    ) -> TestPoint {
        TestPoint {
            radius_m,
            width_m,
            grousers,
            grouser_height_m,
            load_n,
            slip,
            sinkage_m,
            drawbar_pull_n,
            torque_nm,
            grouser_thickness_m: None,
            sinkage_kind: SinkageKind::Tip,
            group: String::new(),
        }
    }

    /// Whether the wheel has lugs that stand above the rim.
    pub fn is_lugged(&self) -> bool {
        self.grousers > 0 && self.grouser_height_m > 0.0
    }

    /// The group of this test: its label, else its wheel geometry.
    pub fn group_key(&self) -> String {
        if self.group.is_empty() {
            format!(
                "r {} b {} N {} h {}",
                self.radius_m, self.width_m, self.grousers, self.grouser_height_m
            )
        } else {
            self.group.clone()
        }
    }
}

/// A measured quantity.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Sinkage \[m\].
    Sinkage,
    /// Drawbar pull \[N\].
    DrawbarPull,
    /// Driving torque \[N m\].
    Torque,
}

impl Quantity {
    /// All quantities, in table order.
    pub const ALL: [Quantity; 3] = [Quantity::Sinkage, Quantity::DrawbarPull, Quantity::Torque];

    /// Output name with unit.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::Sinkage => "sinkage_m",
            Quantity::DrawbarPull => "drawbar_pull_n",
            Quantity::Torque => "torque_nm",
        }
    }

    /// Unit of the quantity.
    pub fn unit(self) -> &'static str {
        match self {
            Quantity::Sinkage => "m",
            Quantity::DrawbarPull => "N",
            Quantity::Torque => "N m",
        }
    }

    /// The measured value of this quantity at a test point, if it was measured.
    pub fn measured_value(self, p: &TestPoint) -> Option<f64> {
        self.measured(p)
    }

    fn measured(self, p: &TestPoint) -> Option<f64> {
        match self {
            Quantity::Sinkage => p.sinkage_m,
            Quantity::DrawbarPull => p.drawbar_pull_n,
            Quantity::Torque => p.torque_nm,
        }
    }
}

/// A model parameter that calibration can fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CalibParam {
    /// a0 of θm = (a0 + a1 λ) θf.
    A0,
    /// a1 of θm = (a0 + a1 λ) θf.
    A1,
    /// Cohesion c \[Pa\].
    Cohesion,
    /// Friction angle φ \[deg in reports, rad inside\].
    FrictionAngle,
    /// Janosi–Hanamoto K (Kx = Ky) \[m\].
    ShearModulus,
    /// Sinkage exponent n0.
    SinkageExponent,
    /// Slip-sinkage coefficient n1 of n = n0 + n1 λ (Ding et al. 2011).
    SlipSinkageN1,
    /// The pressure–sinkage modulus: keq (lumped), kφ (Bekker) or k'φ (Reece).
    Modulus,
    /// Rebound ratio κ.
    Rebound,
    /// Wheel–soil interface friction angle δ \[deg in reports\] (smooth rims).
    InterfaceFriction,
    /// Wheel–soil adhesion ca \[Pa\] (smooth rims).
    Adhesion,
    /// λs of Ding's lug model, re = r + λs h (lugged wheels).
    LugHeightRatio,
}

/// A range of plausible values of a parameter, with where it comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Plausible {
    /// Lower end, in report units.
    pub lo: f64,
    /// Upper end, in report units.
    pub hi: f64,
    /// The source of the range.
    pub source: &'static str,
}

impl CalibParam {
    /// Every parameter, in the order of [`CalibParam::parse`]'s list.
    pub const ALL: [CalibParam; 12] = [
        CalibParam::A0,
        CalibParam::A1,
        CalibParam::Cohesion,
        CalibParam::FrictionAngle,
        CalibParam::ShearModulus,
        CalibParam::SinkageExponent,
        CalibParam::SlipSinkageN1,
        CalibParam::Modulus,
        CalibParam::Rebound,
        CalibParam::InterfaceFriction,
        CalibParam::Adhesion,
        CalibParam::LugHeightRatio,
    ];

    /// Parse a name as given to `--fit`: a0, a1, c, phi, K, n, n1, k (or keq, kphi),
    /// rebound, delta, ca.
    pub fn parse(name: &str) -> Result<CalibParam> {
        Ok(match name.trim() {
            "a0" => CalibParam::A0,
            "a1" => CalibParam::A1,
            "c" | "cohesion" => CalibParam::Cohesion,
            "phi" => CalibParam::FrictionAngle,
            "K" | "k_shear" => CalibParam::ShearModulus,
            "n" | "n0" => CalibParam::SinkageExponent,
            "n1" => CalibParam::SlipSinkageN1,
            "k" | "keq" | "kphi" | "kphi_prime" => CalibParam::Modulus,
            "rebound" | "kappa" => CalibParam::Rebound,
            "delta" => CalibParam::InterfaceFriction,
            "ca" | "adhesion" => CalibParam::Adhesion,
            "lambda_s" | "lug_height_ratio" => CalibParam::LugHeightRatio,
            other => {
                return Err(DesignError::Inconsistent {
                    field: "calibration: --fit".into(),
                    reason: format!(
                        "unknown parameter '{other}'; valid: a0, a1, c, phi, K, n, n1, k (keq/kphi), rebound, delta, ca, lambda_s"
                    ),
                });
            }
        })
    }

    /// Name and unit in reports.
    pub fn label(self, soil: &Soil) -> (&'static str, &'static str) {
        match self {
            CalibParam::A0 => ("a0", "-"),
            CalibParam::A1 => ("a1", "-"),
            CalibParam::Cohesion => ("cohesion_pa", "Pa"),
            CalibParam::FrictionAngle => ("friction_angle_deg", "deg"),
            CalibParam::ShearModulus => ("shear_modulus_m", "m"),
            CalibParam::SinkageExponent => ("n", "-"),
            CalibParam::SlipSinkageN1 => ("slip_sinkage_n1", "-"),
            CalibParam::Modulus => match soil.pressure_sinkage() {
                PressureSinkage::Lumped { .. } => ("keq", "N m^-(n+2)"),
                PressureSinkage::Bekker { .. } => ("kphi", "N m^-(n+2)"),
                PressureSinkage::Reece { .. } => ("kphi_prime", "-"),
            },
            CalibParam::Rebound => ("rebound_ratio", "-"),
            CalibParam::InterfaceFriction => ("interface_friction_angle_deg", "deg"),
            CalibParam::Adhesion => ("adhesion_pa", "Pa"),
            CalibParam::LugHeightRatio => ("lug_height_ratio", "-"),
        }
    }

    pub(crate) fn transform(self) -> Transform {
        match self {
            CalibParam::A1
            | CalibParam::SlipSinkageN1
            | CalibParam::Rebound
            | CalibParam::Adhesion
            | CalibParam::LugHeightRatio => Transform::Linear,
            _ => Transform::Log,
        }
    }

    /// The range in which the model accepts the parameter, in report units, given the
    /// current soil (n1's depends on n0). Infinite ends where there is none.
    pub fn validity(self, soil: &SoilParams) -> (f64, f64) {
        let n0 = soil.pressure_sinkage.exponent();
        match self {
            CalibParam::A0 | CalibParam::Rebound | CalibParam::LugHeightRatio => (0.0, 1.0),
            CalibParam::A1 => (-1.0, 1.0),
            CalibParam::Cohesion | CalibParam::Adhesion | CalibParam::ShearModulus | CalibParam::Modulus => {
                (0.0, f64::INFINITY)
            }
            CalibParam::FrictionAngle | CalibParam::InterfaceFriction => (0.0, 90.0),
            CalibParam::SinkageExponent => (0.0, 3.0),
            CalibParam::SlipSinkageN1 => (-n0, 3.0 - n0),
        }
    }

    /// The plausible range of the parameter, in report units, with its source. The
    /// pressure–sinkage modulus is judged against the soil the calibration starts from
    /// (`start`), the interface strength against the soil's own.
    pub fn plausible(self, start: &SoilParams) -> Plausible {
        let phi_deg = start.friction_angle_rad.to_degrees();
        match self {
            CalibParam::A0 => Plausible {
                lo: 0.2,
                hi: 0.6,
                source: "Wong & Reece 1967 (0.43 for sand); Ishigami et al. 2007 (0.4); Ding et al. 2011 (0.2-0.5 on lunar simulant)",
            },
            CalibParam::A1 => Plausible {
                lo: 0.0,
                hi: 0.4,
                source: "Wong & Reece 1967 (0.32 for sand); Ishigami et al. 2007 (0.15)",
            },
            CalibParam::Cohesion => Plausible {
                lo: 0.0,
                hi: 5000.0,
                source: "Carrier, Olhoeft & Mendell, Lunar Sourcebook (1991) ch. 9: 0.1-1 kPa in situ; dry simulants up to a few kPa (KLS-1 2 kPa)",
            },
            CalibParam::FrictionAngle => Plausible {
                lo: 25.0,
                hi: 55.0,
                source: "Lunar Sourcebook (1991) ch. 9: 30-50 deg for lunar soil; Wong, Theory of Ground Vehicles (2008) table 2.3: 28-45 deg for dry sands",
            },
            CalibParam::ShearModulus => Plausible {
                lo: 0.0005,
                hi: 0.04,
                source: "Wong, Theory of Ground Vehicles (2008) table 2.3 and ch. 2: K from about 1 mm (dense sand) to 25 mm (loose soil); 18 mm lunar nominal",
            },
            CalibParam::SinkageExponent => Plausible {
                lo: 0.2,
                hi: 1.6,
                source: "Wong, Theory of Ground Vehicles (2008) table 2.3: n of measured terrains 0.2-1.6",
            },
            CalibParam::SlipSinkageN1 => Plausible {
                lo: 0.0,
                hi: 1.5,
                source: "Ding et al., J. Terramechanics 48:27 (2011): sinkage grows with slip, n1 > 0, of the order of n0",
            },
            CalibParam::Modulus => {
                let k0 = CalibParam::Modulus.get(start, &ContactParams::default());
                Plausible {
                    lo: 0.1 * k0,
                    hi: 10.0 * k0,
                    source: "a decade either side of the soil's own plate-test value: repeated bevameter tests on one soil agree within tens of per cent (Wong 2008, ch. 2)",
                }
            }
            CalibParam::Rebound => Plausible {
                lo: 0.0,
                hi: 1.0,
                source: "the definition of the rebound ratio",
            },
            CalibParam::InterfaceFriction => Plausible {
                lo: 0.5 * phi_deg,
                hi: phi_deg,
                source: "Potyondy, Geotechnique 11:339 (1961): steel on sand, delta/phi 0.54-0.99",
            },
            CalibParam::Adhesion => Plausible {
                lo: 0.0,
                hi: start.cohesion_pa,
                source: "Potyondy, Geotechnique 11:339 (1961): adhesion below the soil's cohesion",
            },
            CalibParam::LugHeightRatio => Plausible {
                lo: 0.0,
                hi: 1.0,
                source: "its definition (Ding et al. 2011: between the rim and the lug tips)",
            },
        }
    }

    /// The current value in report units (degrees for φ and δ). Without an interface the
    /// start of δ is 2/3 φ (Potyondy 1961's middle for steel on sand), of ca zero.
    pub fn get(self, soil: &SoilParams, contact: &ContactParams) -> f64 {
        match self {
            CalibParam::A0 => contact.a0,
            CalibParam::A1 => contact.a1,
            CalibParam::Cohesion => soil.cohesion_pa,
            CalibParam::FrictionAngle => soil.friction_angle_rad.to_degrees(),
            CalibParam::ShearModulus => soil.shear_modulus_x_m,
            CalibParam::SinkageExponent => soil.pressure_sinkage.exponent(),
            CalibParam::SlipSinkageN1 => contact.slip_sinkage_n1,
            CalibParam::Modulus => match soil.pressure_sinkage {
                PressureSinkage::Lumped { keq, .. } => keq,
                PressureSinkage::Bekker { kphi, .. } => kphi,
                PressureSinkage::Reece { kphi_prime, .. } => kphi_prime,
            },
            CalibParam::Rebound => contact.rebound_ratio,
            CalibParam::InterfaceFriction => contact
                .interface
                .map_or(2.0 / 3.0 * soil.friction_angle_rad.to_degrees(), |i| {
                    i.friction_angle_rad.to_degrees()
                }),
            CalibParam::Adhesion => contact.interface.map_or(0.0, |i| i.adhesion_pa),
            CalibParam::LugHeightRatio => match contact.lugs {
                LugModel::EquivalentRadius { height_ratio } => height_ratio,
                LugModel::EquivalentStress => 0.5,
            },
        }
    }

    /// Set the parameter to `v` (report units) in the soil or contact parameters.
    pub fn set_value(self, v: f64, soil: &mut SoilParams, contact: &mut ContactParams) {
        self.set(v, soil, contact)
    }

    fn set(self, v: f64, soil: &mut SoilParams, contact: &mut ContactParams) {
        let interface = |contact: &ContactParams, soil: &SoilParams| {
            contact.interface.unwrap_or(Interface {
                friction_angle_rad: 2.0 / 3.0 * soil.friction_angle_rad,
                adhesion_pa: 0.0,
            })
        };
        match self {
            CalibParam::A0 => contact.a0 = v,
            CalibParam::A1 => contact.a1 = v,
            CalibParam::Cohesion => soil.cohesion_pa = v,
            CalibParam::FrictionAngle => soil.friction_angle_rad = v.to_radians(),
            CalibParam::ShearModulus => {
                soil.shear_modulus_x_m = v;
                soil.shear_modulus_y_m = v;
            }
            CalibParam::SinkageExponent => match &mut soil.pressure_sinkage {
                PressureSinkage::Lumped { n, .. }
                | PressureSinkage::Bekker { n, .. }
                | PressureSinkage::Reece { n, .. } => *n = v,
            },
            CalibParam::SlipSinkageN1 => contact.slip_sinkage_n1 = v,
            CalibParam::Modulus => match &mut soil.pressure_sinkage {
                PressureSinkage::Lumped { keq, .. } => *keq = v,
                PressureSinkage::Bekker { kphi, .. } => *kphi = v,
                PressureSinkage::Reece { kphi_prime, .. } => *kphi_prime = v,
            },
            CalibParam::Rebound => contact.rebound_ratio = v,
            CalibParam::InterfaceFriction => {
                let mut i = interface(contact, soil);
                i.friction_angle_rad = v.to_radians();
                contact.interface = Some(i);
            }
            CalibParam::Adhesion => {
                let mut i = interface(contact, soil);
                i.adhesion_pa = v;
                contact.interface = Some(i);
            }
            CalibParam::LugHeightRatio => contact.lugs = LugModel::EquivalentRadius { height_ratio: v },
        }
    }
}

/// Relative weights of the measured quantities (default 1 each).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weights {
    /// Weight of sinkage residuals.
    pub sinkage: f64,
    /// Weight of drawbar-pull residuals.
    pub drawbar_pull: f64,
    /// Weight of torque residuals.
    pub torque: f64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            sinkage: 1.0,
            drawbar_pull: 1.0,
            torque: 1.0,
        }
    }
}

impl Weights {
    /// The weight of quantity `q`.
    pub fn of_quantity(&self, q: Quantity) -> f64 {
        self.of(q)
    }

    fn of(&self, q: Quantity) -> f64 {
        match q {
            Quantity::Sinkage => self.sinkage,
            Quantity::DrawbarPull => self.drawbar_pull,
            Quantity::Torque => self.torque,
        }
    }
}

/// The fixed part of a calibration problem.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The soil to start from.
    pub soil: Soil,
    /// The contact parameters to start from.
    pub contact: ContactParams,
    /// Gravity of the tests \[m s⁻²\].
    pub gravity_m_s2: f64,
    /// Grouser thickness \[m\] for lugged test wheels whose data give none; 0: none given,
    /// and a lugged test wheel without its own thickness is an error.
    pub grouser_thickness_m: f64,
    /// Weights of the quantities.
    pub weights: Weights,
}

/// Model against measurement for one quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuantityError {
    /// The quantity.
    pub quantity: Quantity,
    /// Measurements of it.
    pub points: usize,
    /// Root-mean-square error, in the quantity's unit.
    pub rmse: f64,
    /// Mean of |model − measured| / |measured| over the measurements that are not zero
    /// \[-\]; 0 where every measurement is zero (see `zero_skipped`).
    pub mean_relative_error: f64,
    /// Median of the same relative errors \[-\].
    pub median_relative_error: f64,
    /// Measurements of exactly zero, whose relative error has no meaning and is left out
    /// of the two relative errors.
    pub zero_skipped: usize,
}

impl QuantityError {
    /// A note where measurements of zero were left out of the relative errors.
    pub fn zero_note(&self) -> Option<String> {
        (self.zero_skipped > 0).then(|| {
            format!(
                "{}: {} measurement(s) of exactly zero are left out of the relative error",
                self.quantity.name(),
                self.zero_skipped
            )
        })
    }
}

/// How well the data determine the fitted parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Identifiability {
    /// Correlation matrix of the estimates, in the order of the fitted parameters.
    pub correlation: Vec<Vec<f64>>,
    /// Reciprocal condition number of the column-normalised JᵀJ at the solution (1: each
    /// parameter acts on the data independently; near 0: some combination barely does).
    pub reciprocal_condition: f64,
    /// The combination the data determine least, the eigenvector of the smallest
    /// eigenvalue, as (parameter, coefficient) in relative terms (d ln θ for positive
    /// parameters, dθ/|θ| for the others), largest first.
    pub weakest_direction: Vec<(String, f64)>,
}

impl Identifiability {
    /// "K and φ trade off along +0.71 ln K − 0.70 ln φ (reciprocal condition 3.2e-06)".
    pub fn describe(&self) -> String {
        let big: Vec<&(String, f64)> = self.weakest_direction.iter().filter(|(_, c)| c.abs() >= 0.2).collect();
        let terms: Vec<String> = big
            .iter()
            .map(|(n, c)| format!("{}{:.2} {n}", if *c < 0.0 { "−" } else { "+" }, c.abs()))
            .collect();
        let names: Vec<&str> = big.iter().map(|(n, _)| n.as_str()).collect();
        let who = match names.len() {
            0 | 1 => names
                .first()
                .map_or("the parameters".to_string(), |n| format!("{n} alone")),
            _ => format!("{} and {}", names[..names.len() - 1].join(", "), names[names.len() - 1]),
        };
        format!(
            "least determined: {who} trade off along {} (relative changes; reciprocal condition {:.1e})",
            terms.join(" "),
            self.reciprocal_condition
        )
    }
}

/// The outcome of a calibration.
#[derive(Debug, Clone)]
pub struct CalibrationReport {
    /// The fit: values (report units), standard errors, degrees of freedom, R².
    pub fit: FitReport,
    /// The calibrated soil.
    pub soil: Soil,
    /// The calibrated contact parameters.
    pub contact: ContactParams,
    /// Errors per quantity before calibration.
    pub before: Vec<QuantityError>,
    /// Errors per quantity after calibration.
    pub after: Vec<QuantityError>,
    /// Warnings: a parameter at its bound or outside its plausible range, a near-singular
    /// Jacobian, a standard error larger than its value.
    pub warnings: Vec<String>,
    /// Notes (measurements of zero left out of relative errors).
    pub notes: Vec<String>,
    /// Parameters that ended within 1 % of a bound of their valid range.
    pub at_bound: Vec<String>,
    /// Parameters that ended outside their plausible range.
    pub implausible: Vec<String>,
    /// Correlations and the least-determined direction.
    pub identifiability: Identifiability,
}

/// Sinkage, drawbar pull and torque predicted for each test point, or the error of a point
/// whose wheel is buried. The sinkage is the kind each point measured (tip or rim); a
/// lugged wheel takes its own grouser thickness, else `grouser_thickness_m`.
pub fn predict(
    soil: &Soil,
    contact: &ContactParams,
    gravity: f64,
    grouser_thickness_m: f64,
    points: &[TestPoint],
) -> Result<Vec<[f64; 3]>> {
    points
        .iter()
        .map(|p| {
            let g = test_wheel(p, grouser_thickness_m)?;
            let m = WheelTerrain::new(g, soil.clone(), *contact, gravity)?;
            let e = m.equilibrium(p.load_n, p.slip, 0.0, None)?;
            let sinkage = match p.sinkage_kind {
                SinkageKind::Tip => e.forces.sinkage_m,
                SinkageKind::Rim => e.forces.rim_sinkage_m,
            };
            Ok([sinkage, e.forces.fx_n, e.forces.ty_nm])
        })
        .collect()
}

/// The wheel of a test point.
pub fn test_wheel(p: &TestPoint, grouser_thickness_m: f64) -> Result<WheelGeometry> {
    let thickness = if p.is_lugged() {
        let t = p.grouser_thickness_m.unwrap_or(grouser_thickness_m);
        if t.is_nan() || t <= 0.0 {
            return Err(DesignError::BadValue {
                what: "calibration".into(),
                field: "grouser_thickness_m".into(),
                value: t,
                reason: format!(
                    "a wheel with {} lugs of {} m needs a lug thickness > 0: give the data column grouser_thickness_m or --grouser-thickness-m",
                    p.grousers, p.grouser_height_m
                ),
            });
        }
        t
    } else {
        0.0
    };
    Ok(WheelGeometry::new(
        p.radius_m,
        p.width_m,
        Grousers {
            count: p.grousers,
            height_m: p.grouser_height_m,
            thickness_m: thickness,
        },
    )?)
}

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Errors per quantity of predictions `pred` against the measurements in `points`.
pub fn errors(points: &[TestPoint], pred: &[[f64; 3]]) -> Vec<QuantityError> {
    Quantity::ALL
        .iter()
        .enumerate()
        .filter_map(|(k, &q)| {
            let pairs: Vec<(f64, f64)> = points
                .iter()
                .zip(pred)
                .filter_map(|(p, m)| q.measured(p).map(|y| (m[k], y)))
                .collect();
            if pairs.is_empty() {
                return None;
            }
            let n = pairs.len() as f64;
            let rmse = (pairs.iter().map(|(m, y)| (m - y) * (m - y)).sum::<f64>() / n).sqrt();
            let mut rel: Vec<f64> = pairs
                .iter()
                .filter(|(_, y)| *y != 0.0)
                .map(|(m, y)| ((m - y) / y).abs())
                .collect();
            let zero_skipped = pairs.len() - rel.len();
            let mre = if rel.is_empty() {
                0.0
            } else {
                rel.iter().sum::<f64>() / rel.len() as f64
            };
            Some(QuantityError {
                quantity: q,
                points: pairs.len(),
                rmse,
                mean_relative_error: mre,
                median_relative_error: median(&mut rel),
                zero_skipped,
            })
        })
        .collect()
}

/// Shared predictions of every test point at one parameter vector.
type Predictions = std::rc::Rc<Vec<[f64; 3]>>;

/// The residuals of a calibration: one per measurement, with its point, quantity and
/// normalisation, and the model's predictions, cached per parameter vector.
pub(crate) struct Residuals<'a> {
    cal: &'a Calibration,
    points: &'a [TestPoint],
    params: &'a [CalibParam],
    /// (point, quantity index, scale) per residual.
    pub rows: Vec<(usize, usize, f64)>,
    /// Measured values over their scale.
    pub y: Vec<f64>,
    cache: std::cell::RefCell<Vec<(Vec<f64>, Option<Predictions>)>>,
}

impl<'a> Residuals<'a> {
    pub(crate) fn new(cal: &'a Calibration, points: &'a [TestPoint], params: &'a [CalibParam]) -> Self {
        let mut rows = Vec::new();
        let mut y = Vec::new();
        for (k, &q) in Quantity::ALL.iter().enumerate() {
            let w = cal.weights.of(q);
            let vals: Vec<f64> = points.iter().filter_map(|p| q.measured(p)).collect();
            if vals.is_empty() || w == 0.0 {
                continue;
            }
            let rms = (vals.iter().map(|v| v * v).sum::<f64>() / vals.len() as f64).sqrt();
            let scale = if rms > 0.0 { rms / w } else { 1.0 / w };
            for (i, p) in points.iter().enumerate() {
                if let Some(v) = q.measured(p) {
                    rows.push((i, k, scale));
                    y.push(v / scale);
                }
            }
        }
        Residuals {
            cal,
            points,
            params,
            rows,
            y,
            cache: std::cell::RefCell::new(Vec::new()),
        }
    }

    /// The soil and contact parameters at θ (report units), or `None` where the soil
    /// refuses them.
    pub(crate) fn build(&self, theta: &[f64]) -> Option<(Soil, ContactParams)> {
        let (mut s, mut c) = (self.cal.soil.params().clone(), self.cal.contact);
        for (p, &v) in self.params.iter().zip(theta) {
            p.set(v, &mut s, &mut c);
        }
        Soil::new(s).ok().map(|s| (s, c))
    }

    /// The predictions at θ, or `None` where the model has no answer (invalid parameters,
    /// a buried wheel). The last few θ are cached: the solver asks for every residual at
    /// one θ in turn.
    pub(crate) fn predictions(&self, theta: &[f64]) -> Option<std::rc::Rc<Vec<[f64; 3]>>> {
        if let Some((_, v)) = self.cache.borrow().iter().find(|(t, _)| t.as_slice() == theta) {
            return v.clone();
        }
        let v = self.build(theta).and_then(|(s, c)| {
            predict(&s, &c, self.cal.gravity_m_s2, self.cal.grouser_thickness_m, self.points)
                .ok()
                .map(std::rc::Rc::new)
        });
        let mut cache = self.cache.borrow_mut();
        if cache.len() >= 2 * self.params.len() + 4 {
            cache.remove(0);
        }
        cache.push((theta.to_vec(), v.clone()));
        v
    }

    /// Residual i's model value at θ over its scale.
    pub(crate) fn value(&self, theta: &[f64], i: usize) -> Option<f64> {
        let (pt, k, scale) = self.rows[i];
        self.predictions(theta).map(|pr| pr[pt][k] / scale)
    }
}

impl Calibration {
    /// Fit `params` to the measurements in `points`.
    pub fn run(&self, points: &[TestPoint], params: &[CalibParam]) -> Result<CalibrationReport> {
        if params.is_empty() {
            return Err(DesignError::BadValue {
                what: "calibration".into(),
                field: "--fit".into(),
                value: 0.0,
                reason: "name at least one parameter".into(),
            });
        }
        for (i, a) in params.iter().enumerate() {
            if params[..i].contains(a) {
                return Err(DesignError::BadValue {
                    what: "calibration".into(),
                    field: format!("--fit {}", a.label(&self.soil).0),
                    value: f64::NAN,
                    reason: "named twice".into(),
                });
            }
        }
        let res = Residuals::new(self, points, params);
        let base_soil = self.soil.params().clone();
        let base_contact = self.contact;
        let theta0: Vec<f64> = params.iter().map(|p| p.get(&base_soil, &base_contact)).collect();
        for (p, &t) in params.iter().zip(&theta0) {
            if p.transform() == Transform::Log && (t <= 0.0 || t.is_nan()) {
                return Err(DesignError::BadValue {
                    what: "calibration".into(),
                    field: p.label(&self.soil).0.into(),
                    value: t,
                    reason: "a positive parameter can't be fitted from a starting value of zero or less".into(),
                });
            }
        }
        let before_pred = predict(
            &self.soil,
            &self.contact,
            self.gravity_m_s2,
            self.grouser_thickness_m,
            points,
        )?;
        // Penalty prediction for parameters where the model has no answer (invalid
        // combination, buried wheel): the step is rejected by the increase of the residual.
        const PENALTY: f64 = 1e3;
        let labels: Vec<(&str, &str)> = params.iter().map(|p| p.label(&self.soil)).collect();
        let lm_params: Vec<Param> = params
            .iter()
            .zip(&labels)
            .map(|(p, (name, unit))| Param {
                name: (*name).into(),
                unit,
                transform: p.transform(),
            })
            .collect();
        let y = res.y.clone();
        let model = |theta: &[f64], i: usize, grad: &mut [f64]| -> f64 {
            let Some(f0) = res.value(theta, i) else {
                grad.iter_mut().for_each(|g| *g = 0.0);
                return y[i] + PENALTY;
            };
            let mut th = theta.to_vec();
            for j in 0..theta.len() {
                let h = 1e-6 * theta[j].abs().max(1e-3);
                th[j] = theta[j] + h;
                grad[j] = match res.value(&th, i) {
                    Some(f1) => (f1 - f0) / h,
                    None => {
                        th[j] = theta[j] - h;
                        res.value(&th, i).map_or(0.0, |f1| (f0 - f1) / h)
                    }
                };
                th[j] = theta[j];
            }
            f0
        };
        let mut warnings = Vec::new();
        if let Some(w) = conditioning_warning(&lm_params, &theta0, &y, &model) {
            warnings.push(w);
        }
        let fit = fit("wheel-model calibration", &lm_params, &theta0, &y, &model)?;
        let theta: Vec<f64> = fit.params.iter().map(|p| p.value).collect();
        let (soil, contact) = res.build(&theta).ok_or_else(|| DesignError::NoConvergence {
            what: "wheel-model calibration".into(),
            reason: "the fitted parameters are outside the model's valid range".into(),
        })?;
        let after_pred = predict(&soil, &contact, self.gravity_m_s2, self.grouser_thickness_m, points)?;
        let identifiability = identifiability(&lm_params, &theta, &y, &model, &fit);
        if let Some(w) = conditioning_warning(&lm_params, &theta, &y, &model) {
            warnings.push(format!("{w}; {}", identifiability.describe()));
        }
        for p in &fit.params {
            if p.std_error > p.value.abs() {
                warnings.push(format!(
                    "{} = {:.4e} has a standard error ({:.2e}) larger than itself: the data barely determine it",
                    p.name, p.value, p.std_error
                ));
            }
        }
        let mut at_bound = Vec::new();
        let mut implausible = Vec::new();
        for (p, f) in params.iter().zip(&fit.params) {
            let (lo, hi) = p.validity(soil.params());
            let width = hi - lo;
            if width.is_finite() {
                for (end, which) in [(lo, "lower"), (hi, "upper")] {
                    if (f.value - end).abs() <= 0.01 * width {
                        at_bound.push(f.name.clone());
                        warnings.push(format!(
                            "{} = {:.4e} is at its {which} bound {end} (within 1 % of the valid range [{lo}, {hi}]): the data push it to the edge, and its value and standard error mean little",
                            f.name, f.value
                        ));
                    }
                }
            }
            let pl = p.plausible(self.soil.params());
            if f.value < pl.lo || f.value > pl.hi {
                implausible.push(f.name.clone());
                warnings.push(format!(
                    "{} = {:.4e} {} is outside its plausible range [{:.4e}, {:.4e}] ({})",
                    f.name, f.value, f.unit, pl.lo, pl.hi, pl.source
                ));
            }
        }
        warnings.dedup();
        let before = errors(points, &before_pred);
        let after = errors(points, &after_pred);
        let notes = after.iter().filter_map(QuantityError::zero_note).collect();
        Ok(CalibrationReport {
            before,
            after,
            fit,
            soil,
            contact,
            warnings,
            notes,
            at_bound,
            implausible,
            identifiability,
        })
    }
}

/// The scaled Jacobian at θ: columns in relative terms (times |θ|).
fn scaled_jacobian(theta: &[f64], y: &[f64], model: &Model<'_>) -> DMatrix<f64> {
    let p = theta.len();
    let mut j = DMatrix::zeros(y.len(), p);
    let mut g = vec![0.0; p];
    for i in 0..y.len() {
        model(theta, i, &mut g);
        for k in 0..p {
            j[(i, k)] = g[k] * theta[k].abs().max(1e-12);
        }
    }
    j
}

/// Correlations from the fit and the least-determined direction of the column-normalised
/// JᵀJ at θ.
fn identifiability(params: &[Param], theta: &[f64], y: &[f64], model: &Model<'_>, fit: &FitReport) -> Identifiability {
    let p = params.len();
    let correlation = (0..p)
        .map(|a| (0..p).map(|b| fit.correlation[(a, b)]).collect())
        .collect();
    let j = scaled_jacobian(theta, y, model);
    let jtj = j.transpose() * &j;
    let norms: Vec<f64> = (0..p).map(|k| jtj[(k, k)].sqrt().max(f64::MIN_POSITIVE)).collect();
    let a = DMatrix::from_fn(p, p, |r, c| jtj[(r, c)] / (norms[r] * norms[c]));
    let eig = SymmetricEigen::new(a);
    let (mut lo_i, mut lo, mut hi) = (0, f64::INFINITY, 0.0f64);
    for (i, &v) in eig.eigenvalues.iter().enumerate() {
        if v < lo {
            lo = v;
            lo_i = i;
        }
        hi = hi.max(v);
    }
    // The eigenvector is in normalised columns; back to relative parameter changes.
    let v: Vec<f64> = (0..p).map(|k| eig.eigenvectors[(k, lo_i)] / norms[k]).collect();
    let vmax = v.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(f64::MIN_POSITIVE);
    let sign = if v.iter().find(|x| x.abs() == vmax).copied().unwrap_or(1.0) < 0.0 {
        -1.0
    } else {
        1.0
    };
    let mut dir: Vec<(String, f64)> = params
        .iter()
        .zip(&v)
        .map(|(p, &c)| {
            let name = match p.transform {
                Transform::Log => format!(" ln {}", p.name),
                Transform::Linear => format!(" {}", p.name),
            };
            (name.trim().to_string(), sign * c / norm)
        })
        .collect();
    dir.sort_by(|a, b| b.1.abs().total_cmp(&a.1.abs()));
    Identifiability {
        correlation,
        reciprocal_condition: if hi > 0.0 { (lo / hi).max(0.0) } else { 0.0 },
        weakest_direction: dir,
    }
}

/// A warning when the column-normalised JᵀJ at θ has a reciprocal condition number below
/// 1e-8 (near-singular; below 1e-12 the fit itself refuses).
fn conditioning_warning(params: &[Param], theta: &[f64], y: &[f64], model: &Model<'_>) -> Option<String> {
    let p = params.len();
    let j = scaled_jacobian(theta, y, model);
    let jtj = j.transpose() * &j;
    let norms: Vec<f64> = (0..p).map(|k| jtj[(k, k)].sqrt()).collect();
    if let Some(k) = norms.iter().position(|&v| v <= 0.0 || v.is_nan()) {
        return Some(format!(
            "the data do not depend on {}: it is unidentifiable",
            params[k].name
        ));
    }
    let a = DMatrix::from_fn(p, p, |r, c| jtj[(r, c)] / (norms[r] * norms[c]));
    let ev = SymmetricEigen::new(a).eigenvalues;
    let (lo, hi) = ev
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), &v| (l.min(v), h.max(v)));
    let rc = lo / hi;
    (rc < 1e-8).then(|| {
        let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
        format!(
            "the Jacobian is near-singular (reciprocal condition {rc:.1e}): ({}) are poorly separated by these data",
            names.join(", ")
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rover_physics::soil::preset;

    fn setup() -> Calibration {
        Calibration {
            soil: preset("kls1").unwrap(),
            contact: ContactParams::default(),
            gravity_m_s2: 9.81,
            grouser_thickness_m: 0.002,
            weights: Weights::default(),
        }
    }

    fn synthetic(truth: &Calibration) -> Vec<TestPoint> {
        let mut pts = Vec::new();
        for (r, b, w) in [(0.045, 0.06, 48.0), (0.06, 0.10, 48.0), (0.09, 0.11, 80.0)] {
            for slip in [0.2, 0.5, 0.8] {
                pts.push(TestPoint::new(r, b, 0, 0.0, w, slip, None, None, None));
            }
        }
        let pred = predict(&truth.soil, &truth.contact, 9.81, 0.002, &pts).unwrap();
        for (p, m) in pts.iter_mut().zip(pred) {
            p.sinkage_m = Some(m[0]);
            p.drawbar_pull_n = Some(m[1]);
            p.torque_nm = Some(m[2]);
        }
        pts
    }

    #[test]
    fn recovers_parameters_from_exact_synthetic_data() {
        // Data generated with c = 1200 Pa and n1 = 0.2; start from KLS-1 (c = 2000, n1 = 0).
        let mut truth = setup();
        let mut s = truth.soil.params().clone();
        s.cohesion_pa = 1200.0;
        truth.soil = Soil::new(s).unwrap();
        truth.contact.slip_sinkage_n1 = 0.2;
        let pts = synthetic(&truth);
        let r = setup()
            .run(&pts, &[CalibParam::Cohesion, CalibParam::SlipSinkageN1])
            .unwrap();
        assert!((r.fit.params[0].value - 1200.0).abs() < 1.0, "{:?}", r.fit.params);
        assert!((r.fit.params[1].value - 0.2).abs() < 1e-3, "{:?}", r.fit.params);
        assert_eq!(r.fit.dof, 27 - 2);
        for (b, a) in r.before.iter().zip(&r.after) {
            assert!(a.rmse < b.rmse, "{:?} -> {:?}", b, a);
        }
    }

    #[test]
    fn refuses_more_parameters_than_measurements() {
        let pts = vec![TestPoint::new(
            0.06,
            0.1,
            0,
            0.0,
            48.0,
            0.5,
            Some(0.0035),
            Some(10.0),
            None,
        )];
        let e = setup()
            .run(&pts, &[CalibParam::A0, CalibParam::Cohesion, CalibParam::ShearModulus])
            .unwrap_err();
        assert!(
            matches!(
                e,
                DesignError::TooFewPoints {
                    points: 2,
                    params: 3,
                    ..
                }
            ),
            "{e}"
        );
    }

    #[test]
    fn unknown_and_repeated_parameters_are_refused() {
        assert!(CalibParam::parse("zeta").unwrap_err().to_string().contains("zeta"));
        let pts = synthetic(&setup());
        let e = setup().run(&pts, &[CalibParam::A0, CalibParam::A0]).unwrap_err();
        assert!(e.to_string().contains("twice"), "{e}");
    }
}
