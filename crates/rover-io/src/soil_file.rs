//! Soil files (TOML). Angles are in degrees at this edge, with the unit in the key.
//!
//! ```toml
//! name = "kls1"
//! source = "Kim & Yu 2020, Table 1"
//! cohesion_pa = 1999.99
//! friction_angle_deg = 41.55
//! shear_modulus_x_m = 0.0017
//! shear_modulus_y_m = 0.0017      # optional, defaults to shear_modulus_x_m
//! bulk_density_kg_m3 = 1756.0
//! test_gravity_m_s2 = 9.81        # optional: gravity of the soil's own tests
//!
//! [pressure_sinkage]
//! law = "lumped"                  # lumped | bekker | reece
//! keq = 1145300.0                 # N m^-(n+2)
//! n = 0.5425
//! ```

use crate::error::{IoError, Result, parse_toml, read_text};
use rover_physics::soil::{PressureSinkage, Soil, SoilParams};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The pressure–sinkage table of a soil file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "lowercase", deny_unknown_fields)]
pub enum PressureSinkageFile {
    /// σ = (kc/b + kφ) z^n.
    Bekker {
        /// kc \[N m^-(n+1)\].
        kc: f64,
        /// kφ \[N m^-(n+2)\].
        kphi: f64,
        /// n \[-\].
        n: f64,
    },
    /// σ = (c k'c + γ b k'φ) (z/b)^n.
    Reece {
        /// k'c \[-\].
        kc_prime: f64,
        /// k'φ \[-\].
        kphi_prime: f64,
        /// n \[-\].
        n: f64,
    },
    /// σ = keq z^n.
    Lumped {
        /// keq \[N m^-(n+2)\].
        keq: f64,
        /// n \[-\].
        n: f64,
    },
}

/// A soil file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SoilFile {
    /// Identifier.
    pub name: String,
    /// Where the numbers come from.
    #[serde(default)]
    pub source: String,
    /// c \[Pa\].
    pub cohesion_pa: f64,
    /// φ \[deg\].
    pub friction_angle_deg: f64,
    /// Kx \[m\].
    pub shear_modulus_x_m: f64,
    /// Ky \[m\]; defaults to Kx.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_modulus_y_m: Option<f64>,
    /// ρ \[kg m⁻³\].
    pub bulk_density_kg_m3: f64,
    /// Gravity of the soil's own tests \[m s⁻²\]; absent: the parameters hold at the
    /// gravity of use as they stand. A Bekker kφ scales with it (docs/soil.md).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub test_gravity_m_s2: Option<f64>,
    /// The pressure–sinkage law.
    pub pressure_sinkage: PressureSinkageFile,
}

impl From<&SoilParams> for SoilFile {
    fn from(p: &SoilParams) -> Self {
        let pressure_sinkage = match p.pressure_sinkage {
            PressureSinkage::Bekker { kc, kphi, n } => PressureSinkageFile::Bekker { kc, kphi, n },
            PressureSinkage::Reece {
                kc_prime,
                kphi_prime,
                n,
            } => PressureSinkageFile::Reece {
                kc_prime,
                kphi_prime,
                n,
            },
            PressureSinkage::Lumped { keq, n } => PressureSinkageFile::Lumped { keq, n },
        };
        SoilFile {
            name: p.name.clone(),
            source: p.source.clone(),
            cohesion_pa: p.cohesion_pa,
            friction_angle_deg: p.friction_angle_rad.to_degrees(),
            shear_modulus_x_m: p.shear_modulus_x_m,
            shear_modulus_y_m: Some(p.shear_modulus_y_m),
            bulk_density_kg_m3: p.bulk_density_kg_m3,
            test_gravity_m_s2: p.test_gravity_m_s2,
            pressure_sinkage,
        }
    }
}

impl SoilFile {
    /// Convert to SI parameters (degrees to radians).
    pub fn to_params(&self) -> SoilParams {
        let pressure_sinkage = match self.pressure_sinkage {
            PressureSinkageFile::Bekker { kc, kphi, n } => PressureSinkage::Bekker { kc, kphi, n },
            PressureSinkageFile::Reece {
                kc_prime,
                kphi_prime,
                n,
            } => PressureSinkage::Reece {
                kc_prime,
                kphi_prime,
                n,
            },
            PressureSinkageFile::Lumped { keq, n } => PressureSinkage::Lumped { keq, n },
        };
        SoilParams {
            name: self.name.clone(),
            source: self.source.clone(),
            pressure_sinkage,
            cohesion_pa: self.cohesion_pa,
            friction_angle_rad: self.friction_angle_deg.to_radians(),
            shear_modulus_x_m: self.shear_modulus_x_m,
            shear_modulus_y_m: self.shear_modulus_y_m.unwrap_or(self.shear_modulus_x_m),
            bulk_density_kg_m3: self.bulk_density_kg_m3,
            test_gravity_m_s2: self.test_gravity_m_s2,
        }
    }

    /// Parse and validate soil TOML text; `path` names the file in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Soil> {
        let f: SoilFile = parse_toml(text, path)?;
        f.validate(path)
    }

    /// Validate into a [`Soil`], naming the file (and the degree field) in errors.
    pub fn validate(&self, path: &Path) -> Result<Soil> {
        if !(self.friction_angle_deg.is_finite() && self.friction_angle_deg > 0.0 && self.friction_angle_deg < 90.0) {
            return Err(IoError::Invalid {
                path: path.to_path_buf(),
                source: rover_physics::PhysicsError::OutOfRange {
                    field: "friction_angle_deg".into(),
                    value: self.friction_angle_deg,
                    range: rover_physics::Range::Open(0.0, 90.0),
                },
            });
        }
        Soil::new(self.to_params()).map_err(|source| IoError::Invalid {
            path: path.to_path_buf(),
            source,
        })
    }

    /// This soil as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).unwrap_or_default()
    }
}

/// Read and validate a soil file. A wheel file with a `[soil]` table, such as the calibrated
/// model `rover-mdo wheel calibrate` writes, is read as its `[soil]`; see
/// [`load_soil_with_contact`] for its `[contact]` too.
pub fn load_soil(path: &Path) -> Result<Soil> {
    load_soil_with_contact(path).map(|(s, _)| s)
}

/// Whether TOML text is a wheel file with a `[soil]` table rather than a soil file: it has
/// a `soil` table and no top-level `pressure_sinkage`.
fn is_wheel_file_with_soil(text: &str) -> bool {
    text.parse::<toml::Table>()
        .is_ok_and(|t| t.get("soil").is_some_and(toml::Value::is_table) && !t.contains_key("pressure_sinkage"))
}

/// Read and validate a soil file, or the `[soil]` of a wheel file with its `[contact]`
/// table (the calibrated model: fitted contact parameters such as n1 belong with the soil
/// they were fitted with).
pub fn load_soil_with_contact(path: &Path) -> Result<(Soil, Option<crate::ContactFile>)> {
    let text = read_text(path)?;
    if is_wheel_file_with_soil(&text) {
        let w = crate::WheelFile::parse(&text, path)?;
        let soil = w.soil.as_ref().map(|s| s.validate(path)).transpose()?;
        if let Some(soil) = soil {
            return Ok((soil, Some(w.contact)));
        }
    }
    Ok((SoilFile::parse(&text, path)?, None))
}

/// The one soil lookup of every command, the study file and Python: the preset `name`
/// (case-insensitive: `KLS1` is `kls1`), or else the soil file at `name`, resolved against
/// `base` when relative (a study file's folder; `Path::new("")` for the working folder), with
/// the `[contact]` of a calibrated wheel file ([`load_soil_with_contact`]). The name the
/// outputs record is the preset's own, or the path as written.
pub fn soil_by_name(name: &str, base: &Path) -> Result<(String, Soil, Option<crate::ContactFile>)> {
    if let Some(s) = rover_physics::soil::preset(name) {
        return Ok((s.name().to_string(), s, None));
    }
    let full = base.join(name);
    if !name.is_empty() && full.exists() {
        let (soil, contact) = load_soil_with_contact(&full)?;
        return Ok((name.to_string(), soil, contact));
    }
    Err(IoError::UnknownSoil { name: name.into() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rover_physics::soil::{PRESET_NAMES, preset};

    #[test]
    fn regression_a_preset_name_is_found_whatever_its_case() {
        for name in ["kls1", "KLS1", "Kls1", "LUNAR-NOMINAL"] {
            let (n, s, c) = soil_by_name(name, Path::new("")).unwrap();
            assert_eq!(n, name.to_ascii_lowercase());
            assert_eq!(s.name(), n);
            assert!(c.is_none());
        }
        for name in PRESET_NAMES {
            assert_eq!(preset(&name.to_uppercase()).unwrap().name(), *name);
        }
        let e = soil_by_name("kls9", Path::new("")).unwrap_err().to_string();
        assert!(
            e.contains("'kls9'") && e.contains("kls1") && e.contains("existing file"),
            "{e}"
        );
    }

    #[test]
    fn every_preset_round_trips_through_toml() {
        for name in PRESET_NAMES {
            let s = preset(name).unwrap();
            let text = SoilFile::from(s.params()).to_toml();
            let back = SoilFile::parse(&text, Path::new("x.toml")).unwrap();
            assert_eq!(back.params().pressure_sinkage, s.params().pressure_sinkage, "{name}");
            assert!((back.friction_angle_rad() - s.friction_angle_rad()).abs() < 1e-12);
        }
    }

    #[test]
    fn unknown_key_is_named_with_its_line() {
        let text = "name = \"x\"\ncohesion_pa = 1.0\nfriction_angle_deg = 30\nshear_modulus_x_m = 0.01\nbulk_density_kg_m3 = 1600\nporosity = 0.4\n[pressure_sinkage]\nlaw = \"lumped\"\nkeq = 1e6\nn = 1.0\n";
        let e = SoilFile::parse(text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("porosity") && e.contains("line 6"), "{e}");
    }

    #[test]
    fn out_of_range_value_names_the_field_and_file() {
        let text = "name = \"x\"\ncohesion_pa = 1.0\nfriction_angle_deg = 95\nshear_modulus_x_m = 0.01\nbulk_density_kg_m3 = 1600\n[pressure_sinkage]\nlaw = \"lumped\"\nkeq = 1e6\nn = 1.0\n";
        let e = SoilFile::parse(text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(
            e.contains("s.toml") && e.contains("friction_angle_deg") && e.contains("95"),
            "{e}"
        );
    }
}
