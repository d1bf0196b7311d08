//! Wheel files (TOML): the wheel geometry, the contact-model parameters and, optionally,
//! the operating point of a single-wheel test, a `[soil]` table (same keys as a soil file)
//! and the `[calibration]` record that `rover-mdo wheel calibrate` writes. Every field is optional so that
//! command-line flags can fill in or override any of them.
//!
//! ```toml
//! radius_m = 0.06
//! width_m = 0.10
//! grousers = 16                 # count; 0 or absent: smooth
//! grouser_height_m = 0.005
//! grouser_thickness_m = 0.003
//! load_n = 48.0
//! slip = 0.5
//! slip_angle_deg = 0.0
//! gravity_m_s2 = 9.81
//!
//! [contact]
//! a0 = 0.4                      # theta_m = (a0 + a1 slip) theta_f
//! a1 = 0.15
//! rebound_ratio = 0.0
//! slip_sinkage_n1 = 0.0         # n = n0 + n1 slip (Ding et al. 2011)
//! shear = "resultant"           # or "independent" (the seed's form)
//! nodes = 8                     # Gauss-Legendre nodes per segment
//! bulldozing = true
//! interface_friction_angle_deg = 22.0   # optional: rim-soil friction δ (smooth rims)
//! adhesion_pa = 0.0                     # optional: rim-soil adhesion ca (with δ)
//! rut_memory = false                    # rear wheels in the front wheels' ruts (Wong)
//! rut_k0_n_m3 = 0.0                     # unload-reload slope ku = k0 + Au zu
//! rut_au_n_m4 = 5.03e8
//! lug_height_ratio = 0.5                # optional: Ding's lug model, re = r + 0.5 h
//! ```

use crate::error::{Result, parse_toml, read_text};
use rover_physics::wheel::{ContactParams, Interface, LugModel, RepetitiveLoading, ShearMode};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Shear combination in files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShearModeFile {
    /// Janosi–Hanamoto on jx and jy separately (the seed's form).
    Independent,
    /// Janosi–Hanamoto on the resultant displacement.
    Resultant,
}

impl From<ShearModeFile> for ShearMode {
    fn from(s: ShearModeFile) -> Self {
        match s {
            ShearModeFile::Independent => ShearMode::Independent,
            ShearModeFile::Resultant => ShearMode::Resultant,
        }
    }
}

impl From<ShearMode> for ShearModeFile {
    fn from(s: ShearMode) -> Self {
        match s {
            ShearMode::Independent => ShearModeFile::Independent,
            ShearMode::Resultant => ShearModeFile::Resultant,
        }
    }
}

/// The `[contact]` table: contact-model parameters, each defaulting to
/// [`ContactParams::default`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactFile {
    /// a0 \[-\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a0: Option<f64>,
    /// a1 \[-\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a1: Option<f64>,
    /// Rebound ratio κ \[-\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rebound_ratio: Option<f64>,
    /// Slip-sinkage coefficient n1 \[-\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_sinkage_n1: Option<f64>,
    /// Shear combination.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear: Option<ShearModeFile>,
    /// Gauss–Legendre nodes per segment.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nodes: Option<usize>,
    /// Side-face bulldozing on or off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bulldozing: Option<bool>,
    /// Wheel–soil interface friction angle δ \[deg\]; absent: no interface limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface_friction_angle_deg: Option<f64>,
    /// Wheel–soil adhesion ca \[Pa\], with δ (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adhesion_pa: Option<f64>,
    /// Rut memory: rear wheels run in the ruts of the front wheels (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rut_memory: Option<bool>,
    /// k0 of Wong's unload–reload slope ku = k0 + Au zu \[N m⁻³\] (default: LETE sand, 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rut_k0_n_m3: Option<f64>,
    /// Au of Wong's unload–reload slope \[N m⁻⁴\] (default: LETE sand, 5.03e8).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rut_au_n_m4: Option<f64>,
    /// λs of Ding's lug model, re = r + λs h; absent: the seed's equivalent stress.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lug_height_ratio: Option<f64>,
}

impl ContactFile {
    /// Resolve against the defaults. Validation happens where the parameters meet a soil
    /// (`WheelTerrain::new`), which knows the soil's exponent.
    pub fn resolve(&self) -> ContactParams {
        let d = ContactParams::default();
        ContactParams {
            a0: self.a0.unwrap_or(d.a0),
            a1: self.a1.unwrap_or(d.a1),
            rebound_ratio: self.rebound_ratio.unwrap_or(d.rebound_ratio),
            slip_sinkage_n1: self.slip_sinkage_n1.unwrap_or(d.slip_sinkage_n1),
            shear: self.shear.map_or(d.shear, Into::into),
            nodes: self.nodes.unwrap_or(d.nodes),
            bulldozing: self.bulldozing.unwrap_or(d.bulldozing),
            interface: match (self.interface_friction_angle_deg, self.adhesion_pa) {
                (Some(delta), ca) => Some(Interface {
                    friction_angle_rad: delta.to_radians(),
                    adhesion_pa: ca.unwrap_or(0.0),
                }),
                // Adhesion alone: τi = ca.
                (None, Some(ca)) => Some(Interface {
                    friction_angle_rad: 0.0,
                    adhesion_pa: ca,
                }),
                (None, None) => d.interface,
            },
            rut_memory: if self.rut_memory.unwrap_or(false) || self.rut_k0_n_m3.is_some() || self.rut_au_n_m4.is_some()
            {
                let w = RepetitiveLoading::default();
                Some(RepetitiveLoading {
                    k0_n_m3: self.rut_k0_n_m3.unwrap_or(w.k0_n_m3),
                    au_n_m4: self.rut_au_n_m4.unwrap_or(w.au_n_m4),
                })
            } else {
                d.rut_memory
            },
            lugs: self
                .lug_height_ratio
                .map_or(d.lugs, |height_ratio| LugModel::EquivalentRadius { height_ratio }),
        }
    }

    /// Each parameter from `self` where given, else from `other`.
    pub fn or(&self, other: &ContactFile) -> ContactFile {
        ContactFile {
            a0: self.a0.or(other.a0),
            a1: self.a1.or(other.a1),
            rebound_ratio: self.rebound_ratio.or(other.rebound_ratio),
            slip_sinkage_n1: self.slip_sinkage_n1.or(other.slip_sinkage_n1),
            shear: self.shear.or(other.shear),
            nodes: self.nodes.or(other.nodes),
            bulldozing: self.bulldozing.or(other.bulldozing),
            interface_friction_angle_deg: self.interface_friction_angle_deg.or(other.interface_friction_angle_deg),
            adhesion_pa: self.adhesion_pa.or(other.adhesion_pa),
            rut_memory: self.rut_memory.or(other.rut_memory),
            rut_k0_n_m3: self.rut_k0_n_m3.or(other.rut_k0_n_m3),
            rut_au_n_m4: self.rut_au_n_m4.or(other.rut_au_n_m4),
            lug_height_ratio: self.lug_height_ratio.or(other.lug_height_ratio),
        }
    }

    /// Every parameter written out.
    pub fn from_params(p: &ContactParams) -> Self {
        ContactFile {
            a0: Some(p.a0),
            a1: Some(p.a1),
            rebound_ratio: Some(p.rebound_ratio),
            slip_sinkage_n1: Some(p.slip_sinkage_n1),
            shear: Some(p.shear.into()),
            nodes: Some(p.nodes),
            bulldozing: Some(p.bulldozing),
            interface_friction_angle_deg: p.interface.map(|i| i.friction_angle_rad.to_degrees()),
            adhesion_pa: p.interface.map(|i| i.adhesion_pa),
            rut_memory: Some(p.rut_memory.is_some()),
            rut_k0_n_m3: p.rut_memory.map(|r| r.k0_n_m3),
            rut_au_n_m4: p.rut_memory.map(|r| r.au_n_m4),
            lug_height_ratio: match p.lugs {
                LugModel::EquivalentRadius { height_ratio } => Some(height_ratio),
                LugModel::EquivalentStress => None,
            },
        }
    }
}

/// A wheel file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelFile {
    /// Rim radius r \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_m: Option<f64>,
    /// Width b \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width_m: Option<f64>,
    /// Grouser count N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grousers: Option<u32>,
    /// Grouser height h \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grouser_height_m: Option<f64>,
    /// Grouser thickness tg \[m\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grouser_thickness_m: Option<f64>,
    /// Normal load W \[N\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub load_n: Option<f64>,
    /// Slip ratio λ \[-\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip: Option<f64>,
    /// Slip angle β \[deg\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub slip_angle_deg: Option<f64>,
    /// Gravity g \[m s⁻²\].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_m_s2: Option<f64>,
    /// Contact-model parameters.
    #[serde(default)]
    pub contact: ContactFile,
    /// A soil that goes with these contact parameters (written by `wheel calibrate`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub soil: Option<crate::soil_file::SoilFile>,
    /// The record of a calibration that produced this file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<crate::calibration_data::CalibrationRecord>,
}

impl WheelFile {
    /// Parse wheel TOML text; `path` names the file in errors.
    pub fn parse(text: &str, path: &Path) -> Result<WheelFile> {
        parse_toml(text, path)
    }

    /// This file as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }
}

/// Read a wheel file.
pub fn load_wheel_file(path: &Path) -> Result<WheelFile> {
    WheelFile::parse(&read_text(path)?, path)
}

/// The result columns of a wheel's load equilibrium after its sinkage and rim sinkage, in
/// the order of every wheel table (`rover-mdo wheel`, the testbed sweep, Python's
/// `equilibrium_batch`; the names are docs/nomenclature.md's).
pub const EQUILIBRIUM_COLUMNS: [&str; 10] = [
    "entry_angle_deg",
    "max_stress_angle_deg",
    "exit_angle_deg",
    "drawbar_pull_n",
    "lateral_force_n",
    "normal_force_n",
    "torque_nm",
    "moment_x_nm",
    "moment_z_nm",
    "dp_per_w",
];

/// The values of [`EQUILIBRIUM_COLUMNS`] for one equilibrium (angles in degrees, at the
/// edge).
pub fn equilibrium_values(e: &rover_physics::wheel::Equilibrium) -> [f64; 10] {
    let f = &e.forces;
    [
        f.angles.entry.to_degrees(),
        f.angles.max.to_degrees(),
        f.angles.exit.to_degrees(),
        f.fx_n,
        f.fy_n,
        f.fz_n,
        f.ty_nm,
        f.tx_nm,
        f.tz_nm,
        e.dp_per_w(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_a_full_file_and_resolves_contact_defaults() {
        let text = "radius_m = 0.06\nwidth_m = 0.1\ngrousers = 16\ngrouser_height_m = 0.005\n\
                    grouser_thickness_m = 0.003\nload_n = 48\nslip = 0.5\n[contact]\na1 = 0.32\nshear = \"resultant\"\n";
        let f = WheelFile::parse(text, Path::new("w.toml")).unwrap();
        assert_eq!(f.radius_m, Some(0.06));
        assert_eq!(f.grousers, Some(16));
        let c = f.contact.resolve();
        assert_eq!(c.a1, 0.32);
        assert_eq!(c.a0, ContactParams::default().a0);
        assert_eq!(c.shear, ShearMode::Resultant);
        let back = WheelFile::parse(&f.to_toml(), Path::new("w.toml")).unwrap();
        assert_eq!(back, f);
    }

    #[test]
    fn wrong_type_and_unknown_key_are_named() {
        let e = WheelFile::parse("radius_m = \"big\"\n", Path::new("w.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("w.toml") && e.contains("radius_m") && e.contains("line 1"),
            "{e}"
        );
        let e = WheelFile::parse("radius_m = 0.1\n[contact]\nalpha = 1\n", Path::new("w.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("alpha") && e.contains("line 3"), "{e}");
    }
}
