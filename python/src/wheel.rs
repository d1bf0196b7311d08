//! `rover_mdo.Wheel`: the Wong–Reece wheel–terrain model (docs/wheel.md) at one operating
//! point and in batches over numpy arrays.

use crate::batch::{self, Broadcast};
use crate::errors;
use crate::soil::soil_arg;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rayon::prelude::*;
use rover_io::wheel_file::{EQUILIBRIUM_COLUMNS, equilibrium_values};
use rover_physics::PhysicsError;
use rover_physics::wheel::{
    ContactParams, Equilibrium as CoreEquilibrium, Grousers, ShearMode, WheelForces, WheelGeometry, WheelTerrain,
};

/// Contact-model parameters beyond the soil and the wheel (docs/wheel.md).
///
/// a0, a1: θm = (a0 + a1 λ) θf (defaults 0.4, 0.15, Ishigami et al. 2007);
/// rebound_ratio κ: θr = −acos(1 − κ hs/r) (default 0);
/// slip_sinkage_n1: n = n0 + n1 λ (Ding et al. 2011; default 0);
/// shear: "resultant" (default; within Mohr–Coulomb at a slip angle) or "independent" (the seed's eqs. 12–13);
/// nodes: Gauss–Legendre nodes per segment, 2–512 (default 8);
/// bulldozing: side-face bulldozing in the lateral force (default True).
/// They are checked against the soil where a `Wheel` is built.
#[pyclass(module = "rover_mdo", frozen)]
#[derive(Clone)]
pub struct Contact {
    pub inner: ContactParams,
}

#[pymethods]
impl Contact {
    #[new]
    #[pyo3(signature = (*, a0=0.4, a1=0.15, rebound_ratio=0.0, slip_sinkage_n1=0.0, shear="resultant", nodes=8, bulldozing=true))]
    fn new(
        a0: f64,
        a1: f64,
        rebound_ratio: f64,
        slip_sinkage_n1: f64,
        shear: &str,
        nodes: usize,
        bulldozing: bool,
    ) -> PyResult<Self> {
        let shear = match shear {
            "independent" => ShearMode::Independent,
            "resultant" => ShearMode::Resultant,
            other => {
                return Err(errors::value(format!(
                    "shear = {other:?}: use \"independent\" or \"resultant\""
                )));
            }
        };
        Ok(Contact {
            inner: ContactParams {
                a0,
                a1,
                rebound_ratio,
                slip_sinkage_n1,
                shear,
                nodes,
                bulldozing,
                ..ContactParams::default()
            },
        })
    }
    /// a0 in θm = (a0 + a1 λ) θf [-].
    #[getter]
    fn a0(&self) -> f64 {
        self.inner.a0
    }
    /// a1 in θm = (a0 + a1 λ) θf [-].
    #[getter]
    fn a1(&self) -> f64 {
        self.inner.a1
    }
    /// Rebound ratio κ of the exit angle θr = −acos(1 − κ hs/r) [-].
    #[getter]
    fn rebound_ratio(&self) -> f64 {
        self.inner.rebound_ratio
    }
    /// Slip-sinkage coefficient n1 of n = n0 + n1 λ [-].
    #[getter]
    fn slip_sinkage_n1(&self) -> f64 {
        self.inner.slip_sinkage_n1
    }
    /// How the shears combine: "independent" or "resultant".
    #[getter]
    fn shear(&self) -> &'static str {
        shear_name(self.inner.shear)
    }
    /// Gauss–Legendre nodes per segment.
    #[getter]
    fn nodes(&self) -> usize {
        self.inner.nodes
    }
    /// Whether side-face bulldozing enters the lateral force.
    #[getter]
    fn bulldozing(&self) -> bool {
        self.inner.bulldozing
    }
    fn __repr__(&self) -> String {
        let c = &self.inner;
        format!(
            "Contact(a0={}, a1={}, rebound_ratio={}, slip_sinkage_n1={}, shear={:?}, nodes={}, bulldozing={})",
            c.a0,
            c.a1,
            c.rebound_ratio,
            c.slip_sinkage_n1,
            shear_name(c.shear),
            c.nodes,
            if c.bulldozing { "True" } else { "False" }
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let py = slf.py();
        let c = &slf.get().inner;
        let kw = PyDict::new(py);
        kw.set_item("a0", c.a0)?;
        kw.set_item("a1", c.a1)?;
        kw.set_item("rebound_ratio", c.rebound_ratio)?;
        kw.set_item("slip_sinkage_n1", c.slip_sinkage_n1)?;
        kw.set_item("shear", shear_name(c.shear))?;
        kw.set_item("nodes", c.nodes)?;
        kw.set_item("bulldozing", c.bulldozing)?;
        let make = py.import("rover_mdo._pickle")?.getattr("make_contact")?;
        Ok((make, (kw,)))
    }
}

fn shear_name(s: ShearMode) -> &'static str {
    match s {
        ShearMode::Independent => "independent",
        ShearMode::Resultant => "resultant",
    }
}

/// Forces and moments on the wheel at one sinkage, in the wheel frame (x forward, y left,
/// z up), with the contact angles.
#[pyclass(module = "rover_mdo", frozen, get_all)]
#[derive(Clone)]
pub struct Forces {
    /// Sinkage hs of the deepest point [m].
    pub sinkage_m: f64,
    /// Entry angle θf [deg].
    pub entry_angle_deg: f64,
    /// Angle of maximum stress θm [deg].
    pub max_stress_angle_deg: f64,
    /// Exit angle θr [deg].
    pub exit_angle_deg: f64,
    /// Drawbar pull Fx [N].
    pub drawbar_pull_n: f64,
    /// Lateral force Fy [N].
    pub lateral_force_n: f64,
    /// Normal force Fz [N].
    pub normal_force_n: f64,
    /// Driving resistance torque Ty [N m].
    pub torque_nm: f64,
    /// Overturning moment Tx [N m].
    pub moment_x_nm: f64,
    /// Self-aligning moment Tz [N m].
    pub moment_z_nm: f64,
}

impl From<&WheelForces> for Forces {
    fn from(f: &WheelForces) -> Self {
        Forces {
            sinkage_m: f.sinkage_m,
            entry_angle_deg: f.angles.entry.to_degrees(),
            max_stress_angle_deg: f.angles.max.to_degrees(),
            exit_angle_deg: f.angles.exit.to_degrees(),
            drawbar_pull_n: f.fx_n,
            lateral_force_n: f.fy_n,
            normal_force_n: f.fz_n,
            torque_nm: f.ty_nm,
            moment_x_nm: f.tx_nm,
            moment_z_nm: f.tz_nm,
        }
    }
}

#[pymethods]
impl Forces {
    /// Tractive coefficient Fx/Fz [-] (0 without contact).
    #[getter]
    fn tractive_coefficient(&self) -> f64 {
        if self.normal_force_n > 0.0 {
            self.drawbar_pull_n / self.normal_force_n
        } else {
            0.0
        }
    }
    fn __repr__(&self) -> String {
        format!(
            "Forces(sinkage_m={}, drawbar_pull_n={}, normal_force_n={}, torque_nm={}, lateral_force_n={})",
            self.sinkage_m, self.drawbar_pull_n, self.normal_force_n, self.torque_nm, self.lateral_force_n
        )
    }
}

/// The load equilibrium: the sinkage at which Fz = W, and the forces there.
#[pyclass(module = "rover_mdo", frozen, get_all)]
pub struct Equilibrium {
    /// Slip ratio λ [-].
    pub slip: f64,
    /// Slip angle β [deg].
    pub slip_angle_deg: f64,
    /// Normal load W [N].
    pub load_n: f64,
    /// Sinkage hs [m].
    pub sinkage_m: f64,
    /// Entry angle θf [deg].
    pub entry_angle_deg: f64,
    /// Angle of maximum stress θm [deg].
    pub max_stress_angle_deg: f64,
    /// Exit angle θr [deg].
    pub exit_angle_deg: f64,
    /// Drawbar pull Fx [N].
    pub drawbar_pull_n: f64,
    /// Lateral force Fy [N].
    pub lateral_force_n: f64,
    /// Normal force Fz [N] (= W within 1e-7 W).
    pub normal_force_n: f64,
    /// Driving resistance torque Ty [N m].
    pub torque_nm: f64,
    /// Overturning moment Tx [N m].
    pub moment_x_nm: f64,
    /// Self-aligning moment Tz [N m].
    pub moment_z_nm: f64,
    /// Drawbar pull per unit load Fx/W [-].
    pub dp_per_w: f64,
    /// Force evaluations the solve used.
    pub iterations: usize,
}

impl Equilibrium {
    fn new(e: &CoreEquilibrium, slip: f64, slip_angle_deg: f64) -> Self {
        let f = &e.forces;
        Equilibrium {
            slip,
            slip_angle_deg,
            load_n: e.load_n,
            sinkage_m: f.sinkage_m,
            entry_angle_deg: f.angles.entry.to_degrees(),
            max_stress_angle_deg: f.angles.max.to_degrees(),
            exit_angle_deg: f.angles.exit.to_degrees(),
            drawbar_pull_n: f.fx_n,
            lateral_force_n: f.fy_n,
            normal_force_n: f.fz_n,
            torque_nm: f.ty_nm,
            moment_x_nm: f.tx_nm,
            moment_z_nm: f.tz_nm,
            dp_per_w: e.dp_per_w(),
            iterations: e.iterations,
        }
    }
}

#[pymethods]
impl Equilibrium {
    /// The values as a dict, with the column names of docs/nomenclature.md.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in [
            ("slip", self.slip),
            ("slip_angle_deg", self.slip_angle_deg),
            ("load_n", self.load_n),
            ("sinkage_m", self.sinkage_m),
            ("entry_angle_deg", self.entry_angle_deg),
            ("max_stress_angle_deg", self.max_stress_angle_deg),
            ("exit_angle_deg", self.exit_angle_deg),
            ("drawbar_pull_n", self.drawbar_pull_n),
            ("lateral_force_n", self.lateral_force_n),
            ("normal_force_n", self.normal_force_n),
            ("torque_nm", self.torque_nm),
            ("moment_x_nm", self.moment_x_nm),
            ("moment_z_nm", self.moment_z_nm),
            ("dp_per_w", self.dp_per_w),
        ] {
            d.set_item(k, v)?;
        }
        d.set_item("iterations", self.iterations)?;
        d.set_item("status", "ok")?;
        Ok(d)
    }
    fn __repr__(&self) -> String {
        format!(
            "Equilibrium(load_n={}, slip={}, slip_angle_deg={}, sinkage_m={}, drawbar_pull_n={}, torque_nm={}, dp_per_w={}, iterations={})",
            self.load_n,
            self.slip,
            self.slip_angle_deg,
            self.sinkage_m,
            self.drawbar_pull_n,
            self.torque_nm,
            self.dp_per_w,
            self.iterations
        )
    }
}

/// A wheel on a soil under a gravity: the validated Wong–Reece model (docs/wheel.md).
///
/// Forces by quadrature of the stresses over the contact (seed eq. 18):
/// Fx = rs b ∫ (τx cos θ − σ sin θ) dθ, Fz = rs b ∫ (τx sin θ + σ cos θ) dθ,
/// Ty = rs² b ∫ τx dθ, from the exit angle θr to the entry angle θf, with the normal stress
/// σ of the pressure–sinkage law and the shear τ of Janosi–Hanamoto on the shear
/// displacement of the slip. `radius_m` r > 0 and `width_m` b > 0 [m]; grousers of height
/// h ≥ 0 and thickness tg ≥ 0 [m] (rs = r + h); gravity g > 0 [m s⁻²] (9.81, the Earth
/// testbed; the Moon is 1.625).
#[pyclass(module = "rover_mdo", frozen)]
#[derive(Clone)]
pub struct Wheel {
    pub model: WheelTerrain,
}

/// Build the model; errors carry the command line's context (`wheel`, `wheel model`).
pub fn build_model(
    radius_m: f64,
    width_m: f64,
    grousers: Grousers,
    soil: rover_physics::soil::Soil,
    contact: ContactParams,
    gravity_m_s2: f64,
) -> Result<WheelTerrain, (PhysicsError, &'static str)> {
    let g = WheelGeometry::new(radius_m, width_m, grousers).map_err(|e| (e, "wheel"))?;
    WheelTerrain::new(g, soil, contact, gravity_m_s2).map_err(|e| (e, "wheel model"))
}

fn check_slip_angle_deg(field: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v > -90.0 && v < 90.0 {
        Ok(v.to_radians())
    } else {
        Err(errors::value(format!(
            "{field} = {v} is out of range: valid range is (-90, 90)"
        )))
    }
}

#[pymethods]
impl Wheel {
    #[new]
    #[pyo3(signature = (radius_m, width_m, soil=None, *, grousers=0, grouser_height_m=0.0, grouser_thickness_m=0.0,
        contact=None, gravity_m_s2=9.81))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        radius_m: f64,
        width_m: f64,
        soil: Option<&Bound<'_, PyAny>>,
        grousers: u32,
        grouser_height_m: f64,
        grouser_thickness_m: f64,
        contact: Option<&Bound<'_, Contact>>,
        gravity_m_s2: f64,
    ) -> PyResult<Self> {
        let soil = match soil {
            Some(s) => soil_arg(s)?,
            None => crate::soil::resolve("kls1")?,
        };
        let contact = contact.map(|c| c.get().inner).unwrap_or_default();
        let g = Grousers {
            count: grousers,
            height_m: grouser_height_m,
            thickness_m: grouser_thickness_m,
        };
        let model =
            build_model(radius_m, width_m, g, soil, contact, gravity_m_s2).map_err(|(e, c)| errors::physics(e, c))?;
        Ok(Wheel { model })
    }

    /// Rim radius r [m].
    #[getter]
    fn radius_m(&self) -> f64 {
        self.model.geometry().radius_m()
    }
    /// Width b [m].
    #[getter]
    fn width_m(&self) -> f64 {
        self.model.geometry().width_m()
    }
    /// Outer radius rs = r + h [m].
    #[getter]
    fn outer_radius_m(&self) -> f64 {
        self.model.geometry().outer_radius_m()
    }
    /// Number of grousers N.
    #[getter]
    fn grousers(&self) -> u32 {
        self.model.geometry().grousers().count
    }
    /// Grouser height h [m].
    #[getter]
    fn grouser_height_m(&self) -> f64 {
        self.model.geometry().grousers().height_m
    }
    /// Grouser thickness tg [m].
    #[getter]
    fn grouser_thickness_m(&self) -> f64 {
        self.model.geometry().grousers().thickness_m
    }
    /// Grouser area ratio μ = N tg / (2π rs) [-] (seed eq. 9).
    #[getter]
    fn area_ratio(&self) -> f64 {
        self.model.geometry().area_ratio()
    }
    /// The soil.
    #[getter]
    fn soil(&self) -> crate::soil::Soil {
        crate::soil::Soil {
            inner: self.model.soil().clone(),
        }
    }
    /// The contact parameters.
    #[getter]
    fn contact(&self) -> Contact {
        Contact {
            inner: *self.model.contact(),
        }
    }
    /// Gravity g [m s⁻²].
    #[getter]
    fn gravity_m_s2(&self) -> f64 {
        self.model.gravity_m_s2()
    }

    /// Sinkage exponent n = n0 + n1 λ at slip λ [-].
    fn sinkage_exponent(&self, slip: f64) -> f64 {
        self.model.sinkage_exponent(slip)
    }

    /// Contact angles (θf entry, θm maximum stress, θr exit) [deg] at sinkage hs [m] and
    /// slip λ: θf = acos(1 − hs/rs), θm = (a0 + a1 λ) θf, θr = −acos(1 − κ hs/rs).
    fn contact_angles_deg(&self, sinkage_m: f64, slip: f64) -> PyResult<(f64, f64, f64)> {
        rover_physics::error::check(
            "sinkage_m",
            sinkage_m,
            rover_physics::Range::Closed(0.0, self.model.geometry().outer_radius_m()),
        )
        .map_err(|e| errors::physics(e, ""))?;
        let a = self.model.contact_angles(sinkage_m, slip);
        Ok((a.entry.to_degrees(), a.max.to_degrees(), a.exit.to_degrees()))
    }

    /// Forces and moments at sinkage hs ∈ [0, rs] [m], slip λ ∈ [−1, 1] and slip angle
    /// β ∈ (−90, 90) [deg] (seed eq. 18).
    #[pyo3(signature = (sinkage_m, slip, slip_angle_deg=0.0))]
    fn forces(&self, sinkage_m: f64, slip: f64, slip_angle_deg: f64) -> PyResult<Forces> {
        let beta = check_slip_angle_deg("slip_angle_deg", slip_angle_deg)?;
        let f = self
            .model
            .forces_checked(sinkage_m, slip, beta)
            .map_err(|e| errors::physics(e, "forces"))?;
        Ok(Forces::from(&f))
    }

    /// The most the wheel carries at slip λ and slip angle β [deg]: Fz at hs = rs [N].
    #[pyo3(signature = (slip, slip_angle_deg=0.0))]
    fn max_load_n(&self, slip: f64, slip_angle_deg: f64) -> PyResult<f64> {
        let beta = check_slip_angle_deg("slip_angle_deg", slip_angle_deg)?;
        rover_physics::wheel::check_operating_point(slip, beta).map_err(|e| errors::physics(e, ""))?;
        Ok(self.model.max_load_n(slip, beta))
    }

    /// The load equilibrium: the sinkage at which Fz(hs) = W, for load W > 0 [N], slip
    /// λ ∈ [−1, 1] and slip angle β ∈ (−90, 90) [deg], by safeguarded Newton steps on ln Fz
    /// against ln hs, to |Fz − W| ≤ 1e-7 W (docs/wheel.md). Raises `BuriedError` when even
    /// hs = rs does not carry W.
    #[pyo3(signature = (load_n, slip, slip_angle_deg=0.0))]
    fn equilibrium(&self, load_n: f64, slip: f64, slip_angle_deg: f64) -> PyResult<Equilibrium> {
        let beta = check_slip_angle_deg("slip_angle_deg", slip_angle_deg)?;
        let e = self
            .model
            .equilibrium(load_n, slip, beta, None)
            .map_err(|e| errors::physics(e, "load equilibrium"))?;
        Ok(Equilibrium::new(&e, slip, slip_angle_deg))
    }

    /// `equilibrium` over arrays: `load_n`, `slip`, `slip_angle_deg` (and `radius_m`,
    /// `width_m` when given, to vary the geometry) broadcast together, solved in parallel
    /// on `threads` rayon workers (all cores by default) with the GIL released.
    ///
    /// Returns a dict of arrays of the broadcast shape, keyed by the column names of
    /// docs/nomenclature.md (`pandas.DataFrame` takes it as it is once the arrays are 1-D).
    /// A point the wheel cannot carry has status "buried" and NaN values; invalid inputs
    /// raise `ValueError` naming the flat index of the first bad point.
    #[pyo3(signature = (load_n, slip, slip_angle_deg=None, *, radius_m=None, width_m=None, threads=None))]
    #[allow(clippy::too_many_arguments)]
    fn equilibrium_batch<'py>(
        &self,
        py: Python<'py>,
        load_n: &Bound<'py, PyAny>,
        slip: &Bound<'py, PyAny>,
        slip_angle_deg: Option<&Bound<'py, PyAny>>,
        radius_m: Option<&Bound<'py, PyAny>>,
        width_m: Option<&Bound<'py, PyAny>>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let zero = 0.0f64.into_pyobject(py)?.into_any();
        let r0 = self.model.geometry().radius_m().into_pyobject(py)?.into_any();
        let b0 = self.model.geometry().width_m().into_pyobject(py)?.into_any();
        let b = batch::broadcast(&[
            ("load_n", load_n),
            ("slip", slip),
            ("slip_angle_deg", slip_angle_deg.unwrap_or(&zero)),
            ("radius_m", radius_m.unwrap_or(&r0)),
            ("width_m", width_m.unwrap_or(&b0)),
        ])?;
        equilibrium_points(py, &self.model, b, threads)
    }

    /// `forces` over arrays: `sinkage_m`, `slip` and `slip_angle_deg` broadcast together,
    /// evaluated in parallel with the GIL released. Returns a dict of arrays.
    #[pyo3(signature = (sinkage_m, slip, slip_angle_deg=None, *, threads=None))]
    fn forces_batch<'py>(
        &self,
        py: Python<'py>,
        sinkage_m: &Bound<'py, PyAny>,
        slip: &Bound<'py, PyAny>,
        slip_angle_deg: Option<&Bound<'py, PyAny>>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let zero = 0.0f64.into_pyobject(py)?.into_any();
        let b = batch::broadcast(&[
            ("sinkage_m", sinkage_m),
            ("slip", slip),
            ("slip_angle_deg", slip_angle_deg.unwrap_or(&zero)),
        ])?;
        let n = b.len();
        let (h, s, a) = (&b.columns[0], &b.columns[1], &b.columns[2]);
        let rs = self.model.geometry().outer_radius_m();
        let mut beta = Vec::with_capacity(n);
        for i in 0..n {
            rover_physics::error::check("sinkage_m", h[i], rover_physics::Range::Closed(0.0, rs))
                .map_err(|e| errors::physics(e, &format!("at index {i}")))?;
            let br = check_slip_angle_deg("slip_angle_deg", a[i]).map_err(|e| at_index(py, e, i))?;
            rover_physics::wheel::check_operating_point(s[i], br)
                .map_err(|e| errors::physics(e, &format!("at index {i}")))?;
            beta.push(br);
        }
        let pool = batch::pool(threads)?;
        let model = &self.model;
        let out: Vec<WheelForces> = py.detach(|| {
            pool.install(|| {
                (0..n)
                    .into_par_iter()
                    .map(|i| model.forces(h[i], s[i], beta[i]))
                    .collect()
            })
        });
        let d = PyDict::new(py);
        let shape = &b.shape;
        d.set_item("sinkage_m", batch::array(py, shape, h.clone())?)?;
        d.set_item("slip", batch::array(py, shape, s.clone())?)?;
        d.set_item("slip_angle_deg", batch::array(py, shape, a.clone())?)?;
        let col = |f: &dyn Fn(&WheelForces) -> f64| out.iter().map(f).collect::<Vec<f64>>();
        d.set_item(
            "entry_angle_deg",
            batch::array(py, shape, col(&|f| f.angles.entry.to_degrees()))?,
        )?;
        d.set_item(
            "max_stress_angle_deg",
            batch::array(py, shape, col(&|f| f.angles.max.to_degrees()))?,
        )?;
        d.set_item(
            "exit_angle_deg",
            batch::array(py, shape, col(&|f| f.angles.exit.to_degrees()))?,
        )?;
        d.set_item("drawbar_pull_n", batch::array(py, shape, col(&|f| f.fx_n))?)?;
        d.set_item("lateral_force_n", batch::array(py, shape, col(&|f| f.fy_n))?)?;
        d.set_item("normal_force_n", batch::array(py, shape, col(&|f| f.fz_n))?)?;
        d.set_item("torque_nm", batch::array(py, shape, col(&|f| f.ty_nm))?)?;
        d.set_item("moment_x_nm", batch::array(py, shape, col(&|f| f.tx_nm))?)?;
        d.set_item("moment_z_nm", batch::array(py, shape, col(&|f| f.tz_nm))?)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        let g = self.model.geometry();
        format!(
            "Wheel(radius_m={}, width_m={}, soil={:?}, grousers={}, grouser_height_m={}, grouser_thickness_m={}, gravity_m_s2={})",
            g.radius_m(),
            g.width_m(),
            self.model.soil().name(),
            g.grousers().count,
            g.grousers().height_m,
            g.grousers().thickness_m,
            self.model.gravity_m_s2()
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let py = slf.py();
        let m = &slf.get().model;
        let g = m.geometry();
        let kw = PyDict::new(py);
        kw.set_item("radius_m", g.radius_m())?;
        kw.set_item("width_m", g.width_m())?;
        kw.set_item(
            "soil",
            crate::soil::Soil {
                inner: m.soil().clone(),
            },
        )?;
        kw.set_item("grousers", g.grousers().count)?;
        kw.set_item("grouser_height_m", g.grousers().height_m)?;
        kw.set_item("grouser_thickness_m", g.grousers().thickness_m)?;
        kw.set_item("contact", Contact { inner: *m.contact() })?;
        kw.set_item("gravity_m_s2", m.gravity_m_s2())?;
        let make = py.import("rover_mdo._pickle")?.getattr("make_wheel")?;
        Ok((make, (kw,)))
    }
}

fn at_index(py: Python<'_>, e: PyErr, i: usize) -> PyErr {
    let msg = e.value(py).to_string();
    errors::value(format!("at index {i}: {msg}"))
}

/// Status codes of a batch point, the names of `STATUS`.
const STATUS: [&str; 3] = ["ok", "buried", "no-convergence"];

/// The load equilibria of a broadcast batch (columns load, slip, slip angle [deg], radius,
/// width) on the wheel `base` with its geometry replaced per point.
fn equilibrium_points<'py>(
    py: Python<'py>,
    base: &WheelTerrain,
    b: Broadcast,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let n = b.len();
    let [load, slip, beta_deg, radius, width] = &b.columns[..] else {
        unreachable!("five columns")
    };
    let mut beta = Vec::with_capacity(n);
    for i in 0..n {
        let br = check_slip_angle_deg("slip_angle_deg", beta_deg[i]).map_err(|e| at_index(py, e, i))?;
        rover_physics::error::positive("load_n", load[i]).map_err(|e| errors::physics(e, &format!("at index {i}")))?;
        rover_physics::wheel::check_operating_point(slip[i], br)
            .map_err(|e| errors::physics(e, &format!("at index {i}")))?;
        beta.push(br);
    }
    let g0 = *base.geometry();
    let grousers = g0.grousers();
    let pool = batch::pool(threads)?;
    let results: Vec<Result<CoreEquilibrium, (PhysicsError, &'static str)>> = py.detach(|| {
        pool.install(|| {
            (0..n)
                .into_par_iter()
                .map_init(
                    || None::<((u64, u64), WheelTerrain)>,
                    |cache, i| {
                        let key = (radius[i].to_bits(), width[i].to_bits());
                        let model: &WheelTerrain = if key == (g0.radius_m().to_bits(), g0.width_m().to_bits()) {
                            base
                        } else {
                            if cache.as_ref().is_none_or(|(k, _)| *k != key) {
                                let m = build_model(
                                    radius[i],
                                    width[i],
                                    grousers,
                                    base.soil().clone(),
                                    *base.contact(),
                                    base.gravity_m_s2(),
                                )?;
                                *cache = Some((key, m));
                            }
                            &cache.as_ref().expect("just filled").1
                        };
                        model
                            .equilibrium(load[i], slip[i], beta[i], None)
                            .map_err(|e| (e, "load equilibrium"))
                    },
                )
                .collect()
        })
    });
    let mut cols: Vec<Vec<f64>> = (0..1 + EQUILIBRIUM_COLUMNS.len())
        .map(|_| Vec::with_capacity(n))
        .collect();
    let mut iterations: Vec<i64> = Vec::with_capacity(n);
    let mut status: Vec<u8> = Vec::with_capacity(n);
    for (i, r) in results.iter().enumerate() {
        match r {
            Ok(e) => {
                let values = std::iter::once(e.forces.sinkage_m).chain(equilibrium_values(e));
                for (c, v) in cols.iter_mut().zip(values) {
                    c.push(v);
                }
                iterations.push(e.iterations as i64);
                status.push(0);
            }
            Err((PhysicsError::Buried { .. }, _)) | Err((PhysicsError::NoConvergence { .. }, "load equilibrium")) => {
                for c in cols.iter_mut() {
                    c.push(f64::NAN);
                }
                iterations.push(0);
                status.push(if matches!(r, Err((PhysicsError::Buried { .. }, _))) {
                    1
                } else {
                    2
                });
            }
            Err((e, context)) => {
                return Err(errors::physics(e.clone(), &format!("at index {i}: {context}")));
            }
        }
    }
    let shape = &b.shape;
    let d = PyDict::new(py);
    let mut columns = b.columns.into_iter();
    let (load, slip, beta_deg, radius, width) = (
        columns.next().unwrap_or_default(),
        columns.next().unwrap_or_default(),
        columns.next().unwrap_or_default(),
        columns.next().unwrap_or_default(),
        columns.next().unwrap_or_default(),
    );
    d.set_item("radius_m", batch::array(py, shape, radius)?)?;
    d.set_item("width_m", batch::array(py, shape, width)?)?;
    d.set_item("slip", batch::array(py, shape, slip)?)?;
    d.set_item("slip_angle_deg", batch::array(py, shape, beta_deg)?)?;
    d.set_item("load_n", batch::array(py, shape, load)?)?;
    for (name, c) in std::iter::once("sinkage_m").chain(EQUILIBRIUM_COLUMNS).zip(cols) {
        d.set_item(name, batch::array(py, shape, c)?)?;
    }
    d.set_item("iterations", batch::array(py, shape, iterations)?)?;
    d.set_item("status", batch::labels(py, shape, &STATUS, status)?)?;
    Ok(d)
}

/// Load equilibria over arrays, for wheels of any geometry: `load_n`, `slip`,
/// `slip_angle_deg`, `radius_m` and `width_m` broadcast together (numpy's rules), on one
/// soil, contact model, grousers and gravity; see `Wheel.equilibrium_batch`.
#[pyfunction]
#[pyo3(signature = (load_n, slip, slip_angle_deg=None, *, radius_m, width_m, soil=None, grousers=0,
    grouser_height_m=0.0, grouser_thickness_m=0.0, contact=None, gravity_m_s2=9.81, threads=None))]
#[allow(clippy::too_many_arguments)]
pub fn equilibrium_batch<'py>(
    py: Python<'py>,
    load_n: &Bound<'py, PyAny>,
    slip: &Bound<'py, PyAny>,
    slip_angle_deg: Option<&Bound<'py, PyAny>>,
    radius_m: &Bound<'py, PyAny>,
    width_m: &Bound<'py, PyAny>,
    soil: Option<&Bound<'py, PyAny>>,
    grousers: u32,
    grouser_height_m: f64,
    grouser_thickness_m: f64,
    contact: Option<&Bound<'py, Contact>>,
    gravity_m_s2: f64,
    threads: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let zero = 0.0f64.into_pyobject(py)?.into_any();
    let b = batch::broadcast(&[
        ("load_n", load_n),
        ("slip", slip),
        ("slip_angle_deg", slip_angle_deg.unwrap_or(&zero)),
        ("radius_m", radius_m),
        ("width_m", width_m),
    ])?;
    let soil = match soil {
        Some(s) => soil_arg(s)?,
        None => crate::soil::resolve("kls1")?,
    };
    let contact = contact.map(|c| c.get().inner).unwrap_or_default();
    let g = Grousers {
        count: grousers,
        height_m: grouser_height_m,
        thickness_m: grouser_thickness_m,
    };
    // The base model: the first point's geometry (validated with its index on failure).
    let (r0, w0) = (
        b.columns[3].first().copied().unwrap_or(0.1),
        b.columns[4].first().copied().unwrap_or(0.1),
    );
    for i in 0..b.len() {
        WheelGeometry::new(b.columns[3][i], b.columns[4][i], g)
            .map_err(|e| errors::physics(e, &format!("at index {i}: wheel")))?;
    }
    let base = build_model(r0, w0, g, soil, contact, gravity_m_s2)
        .map_err(|(e, c)| errors::physics(e, &format!("at index 0: {c}")))?;
    equilibrium_points(py, &base, b, threads)
}

/// Benchmark helpers: the same work as the bindings, timed in Rust without Python, for the
/// overhead measurements of `python/benchmarks`.
pub mod bench {
    use super::*;

    /// Seconds per cold load-equilibrium solve, over `repeats` calls in a Rust loop.
    #[pyfunction]
    #[pyo3(signature = (wheel, load_n, slip, slip_angle_deg=0.0, repeats=100_000))]
    pub fn rust_equilibrium_seconds(
        py: Python<'_>,
        wheel: &Wheel,
        load_n: f64,
        slip: f64,
        slip_angle_deg: f64,
        repeats: usize,
    ) -> PyResult<f64> {
        let beta = slip_angle_deg.to_radians();
        let m = &wheel.model;
        m.equilibrium(load_n, slip, beta, None)
            .map_err(|e| errors::physics(e, "load equilibrium"))?;
        Ok(py.detach(|| {
            let t = std::time::Instant::now();
            for _ in 0..repeats {
                std::hint::black_box(m.equilibrium(
                    std::hint::black_box(load_n),
                    std::hint::black_box(slip),
                    beta,
                    None,
                ))
                .ok();
            }
            t.elapsed().as_secs_f64() / repeats as f64
        }))
    }

    /// Seconds for the batch of load equilibria of the 1-D arrays, solved in a Rust
    /// `par_iter` on `threads` workers into a `Vec` (no numpy conversion, no dict).
    #[pyfunction]
    #[pyo3(signature = (wheel, load_n, slip, slip_angle_deg, threads=None))]
    pub fn rust_equilibrium_batch_seconds(
        py: Python<'_>,
        wheel: &Wheel,
        load_n: Vec<f64>,
        slip: Vec<f64>,
        slip_angle_deg: Vec<f64>,
        threads: Option<usize>,
    ) -> PyResult<f64> {
        let n = load_n.len();
        if slip.len() != n || slip_angle_deg.len() != n {
            return Err(errors::value("load_n, slip and slip_angle_deg must have one length"));
        }
        let beta: Vec<f64> = slip_angle_deg.iter().map(|d| d.to_radians()).collect();
        let pool = batch::pool(threads)?;
        let m = &wheel.model;
        Ok(py.detach(|| {
            let t = std::time::Instant::now();
            let out: Vec<_> = pool.install(|| {
                (0..n)
                    .into_par_iter()
                    .map(|i| m.equilibrium(load_n[i], slip[i], beta[i], None))
                    .collect()
            });
            std::hint::black_box(out);
            t.elapsed().as_secs_f64()
        }))
    }
}
