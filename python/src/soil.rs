//! `rover_mdo.Soil`: presets, soil files and soils from their parameters.

use crate::errors;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rover_io::soil_file::{PressureSinkageFile, SoilFile};
use rover_physics::soil::{PRESET_NAMES, PressureSinkage};
use std::path::PathBuf;

/// A validated soil: a pressure–sinkage law σ = k zⁿ, Mohr–Coulomb strength
/// τmax = c + σ tan φ and Janosi–Hanamoto shear τ = τmax (1 − e^(−j/K)) (docs/soil.md).
///
/// Build it from its parameters in SI units (angles in degrees), from a preset name with
/// `Soil.preset("kls1")` or from a soil file with `Soil.from_file(path)`.
#[pyclass(module = "rover_mdo", frozen)]
#[derive(Clone)]
pub struct Soil {
    pub inner: rover_physics::soil::Soil,
}

/// Validate a soil file's fields into a soil; the message is the model's, without a file.
pub fn soil_from_file_fields(f: &SoilFile) -> PyResult<rover_physics::soil::Soil> {
    f.validate(std::path::Path::new("")).map_err(|e| match e {
        rover_io::IoError::Invalid { source, .. } => errors::physics(source, ""),
        other => errors::io(other),
    })
}

/// The preset `name` (case-insensitive), or the soil file at `name` when no preset has that
/// name: the command line's `--soil NAME` ([`rover_io::soil_file::soil_by_name`]).
pub fn resolve(name: &str) -> PyResult<rover_physics::soil::Soil> {
    rover_io::soil_file::soil_by_name(name, std::path::Path::new(""))
        .map(|(_, soil, _)| soil)
        .map_err(errors::io)
}

/// A `Soil`, a preset name or a soil-file path.
pub fn soil_arg(obj: &Bound<'_, PyAny>) -> PyResult<rover_physics::soil::Soil> {
    if let Ok(s) = obj.cast::<Soil>() {
        return Ok(s.get().inner.clone());
    }
    if let Ok(p) = obj.extract::<PathBuf>() {
        return resolve(&p.to_string_lossy());
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "soil: expected a rover_mdo.Soil, a preset name or a soil file path",
    ))
}

#[pymethods]
impl Soil {
    /// A soil from its parameters.
    ///
    /// law: "bekker" σ = (kc/b + kφ) zⁿ with `kc` [N m^-(n+1)] and `kphi` [N m^-(n+2)];
    /// "reece" σ = (c k'c + γ b k'φ)(z/b)ⁿ with `kc_prime`, `kphi_prime` [-];
    /// "lumped" σ = keq zⁿ with `keq` [N m^-(n+2)]. n ∈ (0, 3); c ≥ 0 Pa; φ ∈ (0, 90) deg;
    /// Kx, Ky > 0 m (Ky defaults to Kx); ρ > 0 kg m⁻³; test_gravity_m_s2: the gravity of the
    /// soil's own tests (a Bekker kφ scales with it; default: none, used as given).
    #[new]
    #[pyo3(signature = (*, name, law, n, cohesion_pa, friction_angle_deg, shear_modulus_x_m, bulk_density_kg_m3,
        kc=None, kphi=None, kc_prime=None, kphi_prime=None, keq=None, shear_modulus_y_m=None, source=String::new(), test_gravity_m_s2=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        name: String,
        law: &str,
        n: f64,
        cohesion_pa: f64,
        friction_angle_deg: f64,
        shear_modulus_x_m: f64,
        bulk_density_kg_m3: f64,
        kc: Option<f64>,
        kphi: Option<f64>,
        kc_prime: Option<f64>,
        kphi_prime: Option<f64>,
        keq: Option<f64>,
        shear_modulus_y_m: Option<f64>,
        source: String,
        test_gravity_m_s2: Option<f64>,
    ) -> PyResult<Self> {
        let need = |v: Option<f64>, key: &str| v.ok_or_else(|| errors::value(format!("law = \"{law}\" needs {key}")));
        let unused = |given: &[(&str, Option<f64>)]| -> PyResult<()> {
            match given.iter().find(|(_, v)| v.is_some()) {
                Some((k, _)) => Err(errors::value(format!("{k} is not a parameter of law = \"{law}\""))),
                None => Ok(()),
            }
        };
        let pressure_sinkage = match law {
            "bekker" => {
                unused(&[("kc_prime", kc_prime), ("kphi_prime", kphi_prime), ("keq", keq)])?;
                PressureSinkageFile::Bekker {
                    kc: need(kc, "kc")?,
                    kphi: need(kphi, "kphi")?,
                    n,
                }
            }
            "reece" => {
                unused(&[("kc", kc), ("kphi", kphi), ("keq", keq)])?;
                PressureSinkageFile::Reece {
                    kc_prime: need(kc_prime, "kc_prime")?,
                    kphi_prime: need(kphi_prime, "kphi_prime")?,
                    n,
                }
            }
            "lumped" => {
                unused(&[
                    ("kc", kc),
                    ("kphi", kphi),
                    ("kc_prime", kc_prime),
                    ("kphi_prime", kphi_prime),
                ])?;
                PressureSinkageFile::Lumped {
                    keq: need(keq, "keq")?,
                    n,
                }
            }
            other => {
                return Err(errors::value(format!(
                    "law = \"{other}\" is not a pressure-sinkage law; use bekker, reece or lumped"
                )));
            }
        };
        let f = SoilFile {
            name,
            source,
            cohesion_pa,
            friction_angle_deg,
            shear_modulus_x_m,
            shear_modulus_y_m,
            bulk_density_kg_m3,
            test_gravity_m_s2,
            pressure_sinkage,
        };
        Ok(Soil {
            inner: soil_from_file_fields(&f)?,
        })
    }

    /// The preset `name` (see `soil_presets()`), or the soil file at `name` when no preset
    /// has that name.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        Ok(Soil { inner: resolve(name)? })
    }

    /// Read a soil file (TOML, docs/soil.md).
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Ok(Soil {
            inner: rover_io::load_soil(&path).map_err(errors::io)?,
        })
    }

    /// Parse soil-file TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(Soil {
            inner: SoilFile::parse(text, std::path::Path::new("<text>")).map_err(errors::io)?,
        })
    }

    /// Identifier.
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }
    /// Where the numbers come from.
    #[getter]
    fn source(&self) -> String {
        self.inner.params().source.clone()
    }
    /// Pressure–sinkage law: "bekker", "reece" or "lumped".
    #[getter]
    fn law(&self) -> &'static str {
        self.inner.pressure_sinkage().name()
    }
    /// Sinkage exponent n [-].
    #[getter]
    fn n(&self) -> f64 {
        self.inner.pressure_sinkage().exponent()
    }
    /// Cohesion c [Pa].
    #[getter]
    fn cohesion_pa(&self) -> f64 {
        self.inner.cohesion_pa()
    }
    /// Internal friction angle φ [deg].
    #[getter]
    fn friction_angle_deg(&self) -> f64 {
        self.inner.friction_angle_rad().to_degrees()
    }
    /// Shear deformation modulus along the wheel Kx [m].
    #[getter]
    fn shear_modulus_x_m(&self) -> f64 {
        self.inner.shear_modulus_x_m()
    }
    /// Shear deformation modulus across the wheel Ky [m].
    #[getter]
    fn shear_modulus_y_m(&self) -> f64 {
        self.inner.shear_modulus_y_m()
    }
    /// Bulk density ρ [kg m⁻³].
    #[getter]
    fn bulk_density_kg_m3(&self) -> f64 {
        self.inner.bulk_density_kg_m3()
    }

    /// The parameters as a dict, with the keys of `Soil(...)`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let p = self.inner.params();
        d.set_item("name", &p.name)?;
        d.set_item("source", &p.source)?;
        d.set_item("law", p.pressure_sinkage.name())?;
        match p.pressure_sinkage {
            PressureSinkage::Bekker { kc, kphi, n } => {
                d.set_item("kc", kc)?;
                d.set_item("kphi", kphi)?;
                d.set_item("n", n)?;
            }
            PressureSinkage::Reece {
                kc_prime,
                kphi_prime,
                n,
            } => {
                d.set_item("kc_prime", kc_prime)?;
                d.set_item("kphi_prime", kphi_prime)?;
                d.set_item("n", n)?;
            }
            PressureSinkage::Lumped { keq, n } => {
                d.set_item("keq", keq)?;
                d.set_item("n", n)?;
            }
        }
        d.set_item("cohesion_pa", p.cohesion_pa)?;
        d.set_item("friction_angle_deg", p.friction_angle_rad.to_degrees())?;
        d.set_item("shear_modulus_x_m", p.shear_modulus_x_m)?;
        d.set_item("shear_modulus_y_m", p.shear_modulus_y_m)?;
        d.set_item("bulk_density_kg_m3", p.bulk_density_kg_m3)?;
        Ok(d)
    }

    /// The soil as soil-file TOML.
    fn to_toml(&self) -> String {
        SoilFile::from(self.inner.params()).to_toml()
    }

    /// Pressure σ = k zⁿ under a plate of width `width_m` at `sinkage_m` [Pa], under
    /// gravity `gravity_m_s2` (which enters the Reece law's unit weight γ = ρ g).
    #[pyo3(signature = (sinkage_m, width_m, gravity_m_s2=9.81))]
    fn pressure_pa(&self, sinkage_m: f64, width_m: f64, gravity_m_s2: f64) -> f64 {
        self.inner.pressure_sinkage().pressure(
            sinkage_m,
            width_m,
            self.inner.cohesion_pa(),
            self.inner.bulk_density_kg_m3() * gravity_m_s2,
        )
    }

    fn __repr__(&self) -> String {
        format!(
            "<Soil {:?}: {}, n {}, c {} Pa, phi {:.2} deg>",
            self.inner.name(),
            self.inner.pressure_sinkage().name(),
            self.inner.pressure_sinkage().exponent(),
            self.inner.cohesion_pa(),
            self.inner.friction_angle_rad().to_degrees()
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let cls = slf.getattr("from_toml")?;
        Ok((cls, (slf.get().to_toml(),)))
    }
}

/// Names of the soil presets.
#[pyfunction]
pub fn soil_presets() -> Vec<&'static str> {
    PRESET_NAMES.to_vec()
}
