//! Soil fitting (docs/fitting.md) and wheel calibration (docs/calibration.md) on arrays.

use crate::batch;
use crate::errors;
use crate::soil::{Soil, soil_arg};
use crate::wheel::Contact;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rover_design::calibrate::{CalibParam, Calibration, TestPoint, Weights};
use rover_design::fit::{self, FitReport, PlatePoint, ShearCurvePoint, ShearPeakPoint};

fn report<'py>(py: Python<'py>, r: &FitReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("what", &r.what)?;
    let values = PyDict::new(py);
    let errs = PyDict::new(py);
    let units = PyDict::new(py);
    for p in &r.params {
        values.set_item(&p.name, p.value)?;
        errs.set_item(&p.name, p.std_error)?;
        units.set_item(&p.name, &p.unit)?;
    }
    d.set_item("values", values)?;
    d.set_item("std_errors", errs)?;
    d.set_item("units", units)?;
    d.set_item("n_points", r.n_points)?;
    d.set_item("dof", r.dof)?;
    d.set_item("rmse", r.rmse)?;
    d.set_item("residual_std_error", r.residual_std_error)?;
    d.set_item("r_squared", r.r_squared)?;
    d.set_item("evaluations", r.evaluations)?;
    let k = r.params.len();
    let corr: Vec<f64> = (0..k * k).map(|i| r.correlation[(i / k, i % k)]).collect();
    d.set_item("correlation", batch::array(py, &[k, k], corr)?)?;
    d.set_item("notes", r.notes.clone())?;
    Ok(d)
}

fn columns(args: &[(&str, &Bound<'_, PyAny>)]) -> PyResult<Vec<Vec<f64>>> {
    let b = batch::broadcast(args)?;
    if b.shape.len() > 1 {
        return Err(errors::value("the data columns must be 1-D arrays of one length"));
    }
    Ok(b.columns)
}

/// Fit a pressure–sinkage law to bevameter data (plate width b [m], sinkage z [m],
/// pressure σ [Pa], one point per row) by Levenberg–Marquardt on the pressure residuals:
/// law "lumped" σ = keq zⁿ, "bekker" σ = (kc/b + kφ) zⁿ (two or more widths), or "reece"
/// σ = (c k'c + γ b k'φ)(z/b)ⁿ given `cohesion_pa` c and `unit_weight_n_m3` γ = ρ g.
/// Returns the report: `values`, `std_errors` (from the Jacobian at the solution), `units`,
/// `rmse` [Pa], `r_squared`, `dof`, `correlation`, `notes`.
#[pyfunction]
#[pyo3(signature = (width_m, sinkage_m, pressure_pa, *, law="bekker", cohesion_pa=None, unit_weight_n_m3=None))]
pub fn fit_pressure_sinkage<'py>(
    py: Python<'py>,
    width_m: &Bound<'py, PyAny>,
    sinkage_m: &Bound<'py, PyAny>,
    pressure_pa: &Bound<'py, PyAny>,
    law: &str,
    cohesion_pa: Option<f64>,
    unit_weight_n_m3: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let c = columns(&[
        ("width_m", width_m),
        ("sinkage_m", sinkage_m),
        ("pressure_pa", pressure_pa),
    ])?;
    let pts: Vec<PlatePoint> = (0..c[0].len())
        .map(|i| PlatePoint {
            width_m: c[0][i],
            sinkage_m: c[1][i],
            pressure_pa: c[2][i],
        })
        .collect();
    let r = py.detach(|| match law {
        "lumped" => Some(fit::fit_lumped(&pts)),
        "bekker" => Some(fit::fit_bekker(&pts)),
        "reece" => Some(fit::fit_reece(
            &pts,
            cohesion_pa.unwrap_or(f64::NAN),
            unit_weight_n_m3.unwrap_or(f64::NAN),
        )),
        _ => None,
    });
    let r = r
        .ok_or_else(|| errors::value(format!("law = {law:?}: use lumped, bekker or reece")))?
        .map_err(errors::design)?;
    report(py, &r.report)
}

/// Fit the Mohr–Coulomb envelope τmax = c + σ tan φ to peak shear strengths τmax [Pa] at
/// normal stresses σ [Pa] by linear least squares (c fixed at 0 when the free fit gives
/// c < 0). Values `cohesion_pa` [Pa], `friction_angle_rad` [rad] and `friction_angle_deg`
/// [deg], each also in `values`, `std_errors` and `units` under its own name and in its own
/// unit; and `cohesion_fixed_at_zero`.
#[pyfunction]
pub fn fit_mohr_coulomb<'py>(
    py: Python<'py>,
    normal_stress_pa: &Bound<'py, PyAny>,
    shear_strength_pa: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let c = columns(&[
        ("normal_stress_pa", normal_stress_pa),
        ("shear_strength_pa", shear_strength_pa),
    ])?;
    let pts: Vec<ShearPeakPoint> = (0..c[0].len())
        .map(|i| ShearPeakPoint {
            normal_stress_pa: c[0][i],
            shear_strength_pa: c[1][i],
        })
        .collect();
    let r = fit::fit_mohr_coulomb(&pts).map_err(errors::design)?;
    let d = report(py, &r.report)?;
    // The fit reports φ in radians; its value and standard error in degrees go beside them,
    // under the name with the unit.
    if let Some(p) = r.report.params.iter().find(|p| p.name == "friction_angle_rad") {
        for (table, v) in [("values", p.value), ("std_errors", p.std_error)] {
            d.get_item(table)?
                .ok_or_else(|| errors::value(format!("report without {table}")))?
                .set_item("friction_angle_deg", v.to_degrees())?;
        }
        d.get_item("units")?
            .ok_or_else(|| errors::value("report without units"))?
            .set_item("friction_angle_deg", "deg")?;
    }
    d.set_item("cohesion_pa", r.cohesion_pa)?;
    d.set_item("friction_angle_rad", r.friction_angle_rad)?;
    d.set_item("friction_angle_deg", r.friction_angle_rad.to_degrees())?;
    d.set_item("cohesion_fixed_at_zero", r.cohesion_fixed_at_zero)?;
    Ok(d)
}

/// Fit the Janosi–Hanamoto modulus K of τ = τmax (1 − e^(−j/K)) to shear curves: normal
/// stress σ [Pa] (which identifies the curve), shear displacement j [m] and shear stress τ
/// [Pa] per reading, with one plateau τmax per curve. Values `shear_modulus_m` [m] and one
/// `shear_strength_pa@<σ>` [Pa] per curve.
#[pyfunction]
pub fn fit_janosi_hanamoto<'py>(
    py: Python<'py>,
    normal_stress_pa: &Bound<'py, PyAny>,
    displacement_m: &Bound<'py, PyAny>,
    shear_stress_pa: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let c = columns(&[
        ("normal_stress_pa", normal_stress_pa),
        ("displacement_m", displacement_m),
        ("shear_stress_pa", shear_stress_pa),
    ])?;
    let pts: Vec<ShearCurvePoint> = (0..c[0].len())
        .map(|i| ShearCurvePoint {
            normal_stress_pa: c[0][i],
            displacement_m: c[1][i],
            shear_stress_pa: c[2][i],
        })
        .collect();
    let r = py.detach(|| fit::fit_janosi_hanamoto(&pts)).map_err(errors::design)?;
    let d = report(py, &r.report)?;
    d.set_item("shear_modulus_m", r.modulus_m)?;
    Ok(d)
}

/// Calibrate wheel–soil parameters (`fit`, names as `rover-mdo wheel calibrate --fit`: K,
/// n1, phi, keq, ...) to single-wheel tests given as arrays, one test per row: the wheel
/// (`radius_m`, `width_m`, `grousers`, `grouser_height_m`), its `load_n` and `slip`, and
/// what was measured (`sinkage_m`, `drawbar_pull_n`, `torque_nm`; NaN where not measured).
/// Weighted least squares by Levenberg–Marquardt on the relative residuals
/// (docs/calibration.md). `grouser_thickness_m` [m] is the lug thickness of lugged test
/// wheels, with no default, as `--grouser-thickness-m` on the command line: a lugged wheel
/// without it is an error. Returns the report, `soil` (the calibrated `Soil`), `contact`,
/// and the errors `before` and `after` per quantity.
#[pyfunction]
#[pyo3(signature = (*, radius_m, width_m, load_n, slip, sinkage_m=None, drawbar_pull_n=None, torque_nm=None,
    grousers=None, grouser_height_m=None, fit=vec!["K".to_string(), "n1".to_string()], soil=None, contact=None,
    gravity_m_s2=9.81, grouser_thickness_m=None, weights=(1.0, 1.0, 1.0)))]
#[allow(clippy::too_many_arguments)]
pub fn calibrate<'py>(
    py: Python<'py>,
    radius_m: &Bound<'py, PyAny>,
    width_m: &Bound<'py, PyAny>,
    load_n: &Bound<'py, PyAny>,
    slip: &Bound<'py, PyAny>,
    sinkage_m: Option<&Bound<'py, PyAny>>,
    drawbar_pull_n: Option<&Bound<'py, PyAny>>,
    torque_nm: Option<&Bound<'py, PyAny>>,
    grousers: Option<&Bound<'py, PyAny>>,
    grouser_height_m: Option<&Bound<'py, PyAny>>,
    fit: Vec<String>,
    soil: Option<&Bound<'py, PyAny>>,
    contact: Option<&Bound<'py, Contact>>,
    gravity_m_s2: f64,
    grouser_thickness_m: Option<f64>,
    weights: (f64, f64, f64),
) -> PyResult<Bound<'py, PyDict>> {
    let nan = f64::NAN.into_pyobject(py)?.into_any();
    let zero = 0.0f64.into_pyobject(py)?.into_any();
    let c = columns(&[
        ("radius_m", radius_m),
        ("width_m", width_m),
        ("load_n", load_n),
        ("slip", slip),
        ("sinkage_m", sinkage_m.unwrap_or(&nan)),
        ("drawbar_pull_n", drawbar_pull_n.unwrap_or(&nan)),
        ("torque_nm", torque_nm.unwrap_or(&nan)),
        ("grousers", grousers.unwrap_or(&zero)),
        ("grouser_height_m", grouser_height_m.unwrap_or(&zero)),
    ])?;
    let opt = |v: f64| if v.is_nan() { None } else { Some(v) };
    let mut pts = Vec::with_capacity(c[0].len());
    for (i, &g) in c[7].iter().enumerate() {
        if !(g >= 0.0 && g.fract() == 0.0 && g <= u32::MAX as f64) {
            return Err(errors::value(format!(
                "grousers[{i}] = {g}: a count must be a whole number ≥ 0"
            )));
        }
        pts.push(TestPoint::new(
            c[0][i],
            c[1][i],
            g as u32,
            c[8][i],
            c[2][i],
            c[3][i],
            opt(c[4][i]),
            opt(c[5][i]),
            opt(c[6][i]),
        ));
    }
    let params: Vec<CalibParam> = fit
        .iter()
        .map(|n| CalibParam::parse(n))
        .collect::<Result<_, _>>()
        .map_err(errors::design)?;
    rover_physics::error::positive("gravity_m_s2", gravity_m_s2).map_err(|e| errors::physics(e, ""))?;
    if let Some(t) = grouser_thickness_m {
        rover_physics::error::positive("grouser_thickness_m", t).map_err(|e| errors::physics(e, ""))?;
    }
    let soil = match soil {
        Some(s) => soil_arg(s)?,
        None => crate::soil::resolve("kls1")?,
    };
    let cal = Calibration {
        soil,
        contact: contact.map(|c| c.get().inner).unwrap_or_default(),
        gravity_m_s2,
        grouser_thickness_m: grouser_thickness_m.unwrap_or(0.0),
        weights: Weights {
            sinkage: weights.0,
            drawbar_pull: weights.1,
            torque: weights.2,
        },
    };
    let r = py.detach(|| cal.run(&pts, &params)).map_err(errors::design)?;
    let d = report(py, &r.fit)?;
    d.set_item("soil", Soil { inner: r.soil.clone() })?;
    d.set_item("contact", Contact { inner: r.contact })?;
    let errs = |v: &[rover_design::calibrate::QuantityError]| -> PyResult<Bound<'py, PyDict>> {
        let e = PyDict::new(py);
        for q in v {
            let one = PyDict::new(py);
            one.set_item("points", q.points)?;
            one.set_item("rmse", q.rmse)?;
            one.set_item("mean_relative_error", q.mean_relative_error)?;
            e.set_item(q.quantity.name(), one)?;
        }
        Ok(e)
    };
    d.set_item("before", errs(&r.before)?)?;
    d.set_item("after", errs(&r.after)?)?;
    d.set_item("warnings", r.warnings.clone())?;
    Ok(d)
}
