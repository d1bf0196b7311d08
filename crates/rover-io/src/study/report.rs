//! The study's outputs: a CSV per table, `summary.json`, and `report.html`, self-contained
//! with inline SVG plots. Every file is written atomically.

use crate::error::{Result, write_file};
use crate::moo_files::RunFile;
use crate::plot::{BarChart, Figure, LineChart, Marker, Series, Style};
use crate::table::{Cell, Table};
use rover_design::calibrate::CalibrationReport;
use rover_design::study::{
    Constraint, DesignFailure, DesignMetrics, DesignPoint, Formulation, Objective, Optimization, ScenarioRun,
    Sensitivity, StudySpec, TestbedVerification, WheelDesign,
};
use rover_design::testbed::SEED_TESTBED;
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// The seed's reported design points (docs/model.md §5): (name, r, b, f1 = mean tractive
/// coefficient, f2 = mean power margin \[W\]).
pub const SEED_POINTS: [(&str, f64, f64, f64, f64); 2] = [
    ("seed initial", 0.045, 0.06, 0.379, 1.919),
    ("seed optimal", 0.06, 0.10, 0.476, 1.776),
];

/// Everything a study produced.
#[derive(Debug, Clone)]
pub struct StudyOutputs {
    /// The spec that ran.
    pub spec: StudySpec,
    /// Where it came from.
    pub source: String,
    /// Mean power obtained over the mission daylight per state \[W\].
    pub power_by_state: Vec<(String, f64)>,
    /// Panel power over one solar day per state: (hours from the start, W).
    pub power_curves: Vec<(String, Vec<(f64, f64)>)>,
    /// The initial design at the optimization's fidelity.
    pub initial: std::result::Result<DesignMetrics, DesignFailure>,
    /// Sensitivity analysis.
    pub sensitivity: Option<Sensitivity>,
    /// Optimization.
    pub optimization: Option<Optimization>,
    /// Scenario runs.
    pub scenarios: Vec<ScenarioRun>,
    /// Testbed verification.
    pub testbed: Option<TestbedVerification>,
    /// Wall time per stage \[s\].
    pub timings_s: Vec<(String, f64)>,
    /// Worker threads.
    pub threads: usize,
    /// The run's id (`crate::run::new_run_id`), in `summary.json`, the report and the
    /// checkpoint.
    pub run_id: String,
    /// The study under its other formulation (`None`: not run).
    pub other: Option<FormulationRun>,
    /// The seed's reported wheels under both formulations.
    pub seed_wheels: Vec<SeedWheel>,
    /// The command that ran (which stages), recorded in `manifest.json`.
    pub command: super::StudyCommand,
}

/// The study under its other formulation, for the side-by-side comparison (quasi-static).
#[derive(Debug, Clone)]
pub struct FormulationRun {
    /// The spec under that formulation (its objectives, constraints and rule follow it).
    pub spec: StudySpec,
    /// The initial design.
    pub initial: std::result::Result<DesignMetrics, DesignFailure>,
    /// The optimization.
    pub optimization: Optimization,
}

/// One of the seed's reported wheels re-evaluated under both formulations.
#[derive(Debug, Clone)]
pub struct SeedWheel {
    /// `seed initial` or `seed optimal`.
    pub name: String,
    /// The wheel.
    pub design: WheelDesign,
    /// Its metrics under each formulation (quasi-static).
    pub by_formulation: Vec<(Formulation, std::result::Result<DesignMetrics, DesignFailure>)>,
}

/// Least-squares line y = a + s x through points: (slope s, intercept a, R²).
pub fn linear_fit(points: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    let n = points.len() as f64;
    if points.len() < 3 {
        return None;
    }
    let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
    let my = points.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let syy: f64 = points.iter().map(|p| (p.1 - my).powi(2)).sum();
    if sxx <= 0.0 || syy <= 0.0 {
        return None;
    }
    let slope = sxy / sxx;
    Some((slope, my - slope * mx, sxy * sxy / (sxx * syy)))
}

/// The seed formulation's f2 (mean power margin) against f1 (mean tractive coefficient) over
/// a front, when the study has both objectives.
pub fn f2_against_f1(spec: &StudySpec, opt: &Optimization) -> Option<(f64, f64, f64)> {
    let ti = spec
        .objectives
        .iter()
        .position(|x| *x == Objective::TractiveCoefficient)?;
    let pi = spec.objectives.iter().position(|x| *x == Objective::PowerMargin)?;
    let pts: Vec<(f64, f64)> = opt.front.iter().map(|p| (p.objectives[ti], p.objectives[pi])).collect();
    linear_fit(&pts)
}

/// Each objective's smallest and largest value over the front (natural sign).
pub fn front_extent(spec: &StudySpec, opt: &Optimization) -> Vec<(&'static str, f64, f64)> {
    spec.objectives
        .iter()
        .enumerate()
        .map(|(j, o)| {
            let v = opt.front.iter().map(|p| p.objectives[j]);
            (
                o.name(),
                v.clone().fold(f64::INFINITY, f64::min),
                v.fold(f64::NEG_INFINITY, f64::max),
            )
        })
        .collect()
}

/// The bounds and constraints a design lies on: within 0.5 % of the bound's range (the
/// design variables) or of the bound itself (the constraints).
pub fn bounds_hit(spec: &StudySpec, p: &DesignPoint) -> Vec<String> {
    let mut out = Vec::new();
    let near = |v: f64, b: f64, scale: f64| (v - b).abs() <= 0.005 * scale.abs().max(1e-12);
    let (r0, r1) = spec.radius_bounds_m;
    let (b0, b1) = spec.width_bounds_m;
    for (name, v, lo, hi) in [("radius", p.radius_m, r0, r1), ("width", p.width_m, b0, b1)] {
        if near(v, lo, hi - lo) {
            out.push(format!("{name} at its lower bound {lo} m"));
        }
        if near(v, hi, hi - lo) {
            out.push(format!("{name} at its upper bound {hi} m"));
        }
    }
    let ar = p.width_m / (2.0 * p.radius_m);
    let outer = 2.0 * (p.radius_m + spec.initial.grousers.height_m);
    for c in &spec.constraints {
        match *c {
            Constraint::AspectRatio { min, max } => {
                if near(ar, min, min) {
                    out.push(format!("b/(2r) on its lower limit {min}"));
                }
                if near(ar, max, max) {
                    out.push(format!("b/(2r) on its upper limit {max}"));
                }
            }
            Constraint::StowageDiameter { max_m } if near(outer, max_m, max_m) => {
                out.push(format!("outer diameter on the stowage limit {max_m} m"));
            }
            Constraint::MinPowerMargin { min_w } if near(p.metrics.min_power_margin_w(), min_w, 1.0) => {
                out.push(format!("smallest power margin on its limit {min_w} W"));
            }
            Constraint::MaxWheelTorque { max_nm } if near(p.metrics.peak_torque_nm(), max_nm, max_nm) => {
                out.push(format!("peak wheel torque on the rating {max_nm} N m"));
            }
            _ => {}
        }
    }
    out
}

fn run_json(
    spec: &StudySpec,
    initial: &std::result::Result<DesignMetrics, DesignFailure>,
    opt: &Optimization,
) -> Value {
    json!({
        "formulation": spec.formulation.name(),
        "objectives": spec.objectives.iter().map(|o| o.name()).collect::<Vec<_>>(),
        "constraints": spec.constraints.iter().map(|c| c.describe()).collect::<Vec<_>>(),
        "choice_rule": spec.choice.describe(),
        "initial": match initial {
            Ok(m) => metrics_json(m, spec.initial.radius_m, spec.initial.width_m),
            Err(f) => json!({"infeasible": format!("{}: {}", f.state, f.error)}),
        },
        "chosen": opt.chosen.as_ref().map(|c| metrics_json(&c.metrics, c.radius_m, c.width_m)),
        "chosen_on_bounds": opt.chosen.as_ref().map(|c| bounds_hit(spec, c)),
        "front_size": opt.front.len(),
        "front_extent": front_extent(spec, opt).iter()
            .map(|(n, lo, hi)| json!({"objective": n, "min": lo, "max": hi})).collect::<Vec<_>>(),
        "f2_vs_f1": f2_against_f1(spec, opt).map(|(s, a, r2)| json!({"slope_w": s, "intercept_w": a, "r_squared": r2})),
        "infeasible": opt.infeasible_report,
    })
}

/// Per formulation: the chosen design, the front's extent, the bounds the chosen design lies
/// on, and (with both seed objectives) the slope and R² of f2 against f1.
fn formulations_json(o: &StudyOutputs) -> Vec<Value> {
    let mut v = Vec::new();
    if let Some(opt) = &o.optimization {
        v.push(run_json(&o.spec, &o.initial, opt));
    }
    if let Some(r) = &o.other {
        v.push(run_json(&r.spec, &r.initial, &r.optimization));
    }
    v
}

fn seed_wheels_json(o: &StudyOutputs) -> Vec<Value> {
    o.seed_wheels
        .iter()
        .map(|w| {
            json!({
                "name": w.name,
                "radius_m": w.design.radius_m,
                "width_m": w.design.width_m,
                "by_formulation": w.by_formulation.iter().map(|(f, m)| json!({
                    "formulation": f.name(),
                    "metrics": match m {
                        Ok(m) => metrics_json(m, w.design.radius_m, w.design.width_m),
                        Err(e) => json!({"infeasible": format!("{}: {}", e.state, e.error)}),
                    },
                })).collect::<Vec<_>>(),
            })
        })
        .collect()
}

/// The 2-D projections of a front (every pair of objectives), with the feasible final
/// population, the chosen design and the initial one.
fn front_projections(
    spec: &StudySpec,
    initial: &std::result::Result<DesignMetrics, DesignFailure>,
    opt: &Optimization,
) -> Option<Figure> {
    let m = spec.objectives.len();
    if m < 2 || opt.front.is_empty() {
        return None;
    }
    let label = |o: Objective| match o {
        Objective::TractiveCoefficient => "mean tractive coefficient (-)".to_string(),
        Objective::Capability => "mean capability, net of the slope (-)".to_string(),
        Objective::PowerMargin => "mean power margin (W)".to_string(),
        Objective::MaxSinkage => "largest sinkage (m)".to_string(),
        Objective::WheelMass => "wheel mass (kg)".to_string(),
        Objective::MobilityMass => "mobility mass, wheels + drives (kg)".to_string(),
        Objective::MissionDistance => "mission distance (m)".to_string(),
    };
    let natural = |j: usize, f: f64| if spec.objectives[j].maximised() { -f } else { f };
    let mut panels = Vec::new();
    for a in 0..m {
        for b in a + 1..m {
            let (oa, ob) = (spec.objectives[a], spec.objectives[b]);
            let pop: Vec<(f64, f64)> = opt
                .state
                .population
                .iter()
                .filter(|p| p.is_feasible())
                .map(|p| (natural(a, p.f[a]), natural(b, p.f[b])))
                .collect();
            let front: Vec<(f64, f64)> = opt.front.iter().map(|p| (p.objectives[a], p.objectives[b])).collect();
            let short = |o: Objective| human(o.name()).split(" (").next().unwrap_or_default().to_string();
            let mut c = LineChart::new(format!("{} against {}", short(ob), short(oa)), label(oa), label(ob))
                .with_series(Series::new("final population (feasible)", pop, Style::Rings))
                .with_series(Series::new("front", front, Style::Points));
            if let Ok(im) = initial {
                c = c.with_marker(Marker::new("initial", (im.value(oa), im.value(ob))));
            }
            if let Some(ch) = &opt.chosen {
                c = c.with_marker(Marker::new("chosen", (ch.objectives[a], ch.objectives[b])));
            }
            panels.push(c);
        }
    }
    let cols = panels.len().min(3);
    Some(Figure::new(
        format!("Front of the {} formulation: 2-D projections", spec.formulation.name()),
        cols,
        panels,
    ))
}

fn metrics_json(m: &DesignMetrics, r: f64, b: f64) -> Value {
    json!({
        "radius_m": r,
        "width_m": b,
        "aspect_ratio": b / (2.0 * r),
        "tractive_coefficient": m.tractive_coefficient(),
        "power_margin_w": m.power_margin_w(),
        "min_power_margin_w": m.min_power_margin_w(),
        "max_sinkage_m": m.max_sinkage_m(),
        "wheel_mass_kg": m.wheel_mass_kg,
        "mission_distance_m": m.mission_distance_m(),
        "capability": m.capability(),
        "drive_mass_kg": m.drive_mass_kg,
        "mobility_mass_kg": m.mobility_mass_kg(),
        "rover_mass_kg": m.rover_mass_kg,
        "peak_torque_nm": m.peak_torque_nm(),
        "states": m.states,
    })
}

/// `summary.json`.
pub fn summary_json(o: &StudyOutputs) -> Value {
    let s = &o.spec;
    let initial = match &o.initial {
        Ok(m) => metrics_json(m, s.initial.radius_m, s.initial.width_m),
        Err(f) => json!({"radius_m": s.initial.radius_m, "width_m": s.initial.width_m,
            "infeasible": format!("{}: {}", f.state, f.error)}),
    };
    let (chosen, front_size, infeasible) = match &o.optimization {
        Some(opt) => (
            opt.chosen
                .as_ref()
                .map(|c| metrics_json(&c.metrics, c.radius_m, c.width_m)),
            opt.front.len(),
            opt.infeasible_report.clone(),
        ),
        None => (None, 0, None),
    };
    let scenarios: Vec<Value> = o
        .scenarios
        .iter()
        .map(|r| match &r.summary {
            Ok(sm) => json!({"rover": r.rover, "scenario": r.scenario, "radius_m": r.design.radius_m,
                "width_m": r.design.width_m, "sinkage_max_m": sm.sinkage_max_m,
                "tractive_coefficient_max": sm.tractive_coefficient_max, "torque_mean_nm": sm.torque_mean_nm,
                "power_margin_w": sm.power_margin_w, "mission_distance_m": sm.mission_distance_m,
                "cross_track_max_m": sm.cross_track_max_m}),
            Err(e) => json!({"rover": r.rover, "scenario": r.scenario, "failed": e.to_string()}),
        })
        .collect();
    json!({
        "study": s.name,
        "source": o.source,
        "command": o.command.name(),
        "stages": o.command.stages(),
        "seed": s.seed,
        "formulation": s.formulation.name(),
        "optimization_fidelity": s.optimization_fidelity.name(),
        "choice_rule": s.choice.describe(),
        "provenance": provenance(s),
        "formulations": formulations_json(o),
        "seed_wheels": seed_wheels_json(o),
        "objectives": s.objectives.iter().map(|o| o.name()).collect::<Vec<_>>(),
        "constraints": s.constraints.iter().map(|c| c.describe()).collect::<Vec<_>>(),
        "initial": initial,
        "chosen": chosen,
        "front_size": front_size,
        "infeasible": infeasible,
        "seed_reported": SEED_POINTS.iter().map(|p| json!({"name": p.0, "radius_m": p.1, "width_m": p.2,
            "tractive_coefficient": p.3, "power_margin_w": p.4})).collect::<Vec<_>>(),
        "power_obtained_w": o.power_by_state.iter().map(|(n, p)| json!({"state": n, "power_obtained_w": p})).collect::<Vec<_>>(),
        "sensitivity_ranking": o.sensitivity.as_ref().map(|x| x.ranking().iter()
            .map(|(p, v)| json!({"parameter": p.name(), "mean_abs_elasticity": v})).collect::<Vec<_>>()),
        "scenarios": scenarios,
        "calibration": o.testbed.as_ref().and_then(|t| t.calibration.as_ref()).map(calibration_json),
        "timings_s": o.timings_s.iter().map(|(k, v)| json!({"stage": k, "wall_s": v})).collect::<Vec<_>>(),
        "threads": o.threads,
        "run_id": o.run_id,
    })
}

fn calibration_json(c: &CalibrationReport) -> Value {
    json!({
        "parameters": c.fit.params.iter().map(|p| json!({"name": p.name, "value": p.value, "std_error": p.std_error})).collect::<Vec<_>>(),
        "dof": c.fit.dof,
        "before": c.before.iter().map(|e| json!({"quantity": e.quantity.name(), "rmse": e.rmse, "mean_relative_error": e.mean_relative_error})).collect::<Vec<_>>(),
        "after": c.after.iter().map(|e| json!({"quantity": e.quantity.name(), "rmse": e.rmse, "mean_relative_error": e.mean_relative_error})).collect::<Vec<_>>(),
        "warnings": c.warnings,
    })
}

/// The tables of a study, each with its CSV file name.
pub fn tables(o: &StudyOutputs) -> Vec<(&'static str, Table)> {
    let mut out = Vec::new();
    let mut t = Table::new(["state", "power_obtained_w"]);
    for (n, p) in &o.power_by_state {
        t.push(vec![n.as_str().into(), (*p).into()]);
    }
    out.push(("power_by_state.csv", t));

    if let Some(se) = &o.sensitivity {
        let mut t = Table::new(["rank", "parameter", "mean_abs_elasticity"]);
        for (i, (p, v)) in se.ranking().iter().enumerate() {
            t.push(vec![(i + 1).into(), p.name().into(), (*v).into()]);
        }
        out.push(("sensitivity_ranking.csv", t));
        let mut cols = vec!["parameter".to_string(), "response".to_string()];
        cols.extend(o.spec.states.iter().map(|s| s.name.clone()));
        let mut t = Table::new(cols.clone());
        for e in &se.elasticities {
            for (resp, vals) in [("drawbar_pull", &e.drawbar_pull), ("power_used", &e.power_used)] {
                let mut row: Vec<Cell> = vec![e.param.name().into(), resp.into()];
                row.extend(vals.iter().map(|v| Cell::from(*v)));
                t.push(row);
            }
        }
        out.push(("sensitivity_elasticity.csv", t));
        let mut t = Table::new(cols);
        for m in &se.morris {
            for (resp, vals) in [
                ("drawbar_pull_mu_star_n", &m.drawbar_pull_mu_star),
                ("power_used_mu_star_w", &m.power_used_mu_star),
            ] {
                let mut row: Vec<Cell> = vec![m.param.name().into(), resp.into()];
                row.extend(vals.iter().map(|v| Cell::from(*v)));
                t.push(row);
            }
        }
        out.push(("sensitivity_morris.csv", t));
        let mut t = Table::new(["parameter", "value", "state", "drawbar_pull_n", "power_used_w"]);
        for p in &se.sweeps {
            for (k, st) in o.spec.states.iter().enumerate() {
                t.push(vec![
                    p.param.name().into(),
                    p.param.to_table(p.value).into(),
                    st.name.as_str().into(),
                    p.responses.drawbar_pull_n[k].into(),
                    p.responses.power_used_w[k].into(),
                ]);
            }
        }
        out.push(("sensitivity_sweeps.csv", t));
    }

    if let Some(opt) = &o.optimization {
        let mut cols = vec![
            "radius_m".to_string(),
            "width_m".to_string(),
            "aspect_ratio".to_string(),
        ];
        cols.extend(o.spec.objectives.iter().map(|x| x.name().to_string()));
        cols.push("max_sinkage_m".into());
        let mut t = Table::new(cols);
        for p in &opt.front {
            let mut row: Vec<Cell> = vec![
                p.radius_m.into(),
                p.width_m.into(),
                (p.width_m / (2.0 * p.radius_m)).into(),
            ];
            row.extend(p.objectives.iter().map(|v| Cell::from(*v)));
            row.push(p.metrics.max_sinkage_m().into());
            t.push(row);
        }
        out.push(("pareto_front.csv", t));
    }

    if !o.scenarios.is_empty() {
        let mut t = Table::new([
            "rover",
            "scenario",
            "radius_m",
            "width_m",
            "sinkage_max_m",
            "tractive_coefficient_max",
            "tractive_coefficient_mean",
            "torque_mean_nm",
            "torque_max_nm",
            "power_used_mean_w",
            "power_margin_w",
            "mission_distance_m",
            "cross_track_max_m",
            "status",
        ]);
        for r in &o.scenarios {
            let mut row: Vec<Cell> = vec![
                r.rover.as_str().into(),
                r.scenario.as_str().into(),
                r.design.radius_m.into(),
                r.design.width_m.into(),
            ];
            match &r.summary {
                Ok(s) => {
                    row.extend(
                        [
                            s.sinkage_max_m,
                            s.tractive_coefficient_max,
                            s.tractive_coefficient_mean,
                            s.torque_mean_nm,
                            s.torque_max_nm,
                            s.power_used_mean_w,
                            s.power_margin_w,
                            s.mission_distance_m,
                            s.cross_track_max_m,
                        ]
                        .map(Cell::from),
                    );
                    row.push("ok".into());
                }
                Err(e) => {
                    row.extend((0..9).map(|_| Cell::Empty));
                    row.push(e.to_string().into());
                }
            }
            t.push(row);
        }
        out.push(("scenarios.csv", t));
    }

    if let Some(tb) = &o.testbed {
        let mut t = Table::new(["wheel", "model", "slip", "sinkage_m", "dp_per_w", "torque_nm"]);
        for c in &tb.curves {
            for p in &c.points {
                t.push(vec![
                    c.wheel.as_str().into(),
                    c.model.as_str().into(),
                    p.0.into(),
                    p.1.into(),
                    p.2.into(),
                    p.3.into(),
                ]);
            }
        }
        out.push(("testbed_sweeps.csv", t));
        if let Some(cal) = &tb.calibration {
            out.push(("calibration_errors.csv", crate::calibration_data::error_table(cal)));
        }
    }
    out
}

/// One of the chart types of [`crate::plot`].
#[derive(Debug, Clone)]
pub enum AnyChart {
    /// x–y chart.
    Line(LineChart),
    /// Grouped bars.
    Bar(BarChart),
    /// Panels.
    Figure(Figure),
}

impl AnyChart {
    /// The chart as SVG text.
    pub fn to_svg(&self) -> Result<String> {
        match self {
            AnyChart::Line(c) => c.to_svg(),
            AnyChart::Bar(c) => c.to_svg(),
            AnyChart::Figure(c) => c.to_svg(),
        }
    }
    /// Save to an `.svg` or `.png` file.
    pub fn save(&self, path: &Path) -> Result<()> {
        match self {
            AnyChart::Line(c) => c.save(path),
            AnyChart::Bar(c) => c.save(path),
            AnyChart::Figure(c) => c.save(path),
        }
    }
}

/// The figures of a study, each with its file stem.
pub fn figures(o: &StudyOutputs) -> Vec<(&'static str, AnyChart)> {
    let mut out: Vec<(&'static str, AnyChart)> = Vec::new();
    let mut power = LineChart::new(
        "Panel power over one solar day, per driving state",
        "time from start (h)",
        "power obtained (W)",
    );
    for (n, pts) in &o.power_curves {
        power = power.with_series(Series::new(n.clone(), pts.clone(), Style::Line));
    }
    if !o.power_curves.is_empty() {
        out.push(("power", AnyChart::Line(power)));
    }

    if let Some(se) = &o.sensitivity {
        let rank = se.ranking();
        let mean_abs = |vals: &[Option<f64>]| {
            let v: Vec<f64> = vals.iter().flatten().map(|x| x.abs()).collect();
            if v.is_empty() {
                f64::NAN
            } else {
                v.iter().sum::<f64>() / v.len() as f64
            }
        };
        let order: Vec<_> = rank.iter().map(|(p, _)| *p).collect();
        let el = |p| se.elasticities.iter().find(|e| e.param == p);
        out.push((
            "sensitivity",
            AnyChart::Bar(BarChart {
                title: "Sensitivity: mean |elasticity| over the driving states (seed Fig. 10)".into(),
                y_label: "|(∂Y/Y)/(∂x/x)| (-)".into(),
                categories: order.iter().map(|p| p.name().to_string()).collect(),
                groups: vec![
                    (
                        "drawbar pull".into(),
                        order
                            .iter()
                            .map(|p| el(*p).map_or(f64::NAN, |e| mean_abs(&e.drawbar_pull)))
                            .collect(),
                    ),
                    (
                        "power consumed".into(),
                        order
                            .iter()
                            .map(|p| el(*p).map_or(f64::NAN, |e| mean_abs(&e.power_used)))
                            .collect(),
                    ),
                ],
                ..BarChart::default()
            }),
        ));
    }

    if let Some(opt) = &o.optimization {
        let ti = o
            .spec
            .objectives
            .iter()
            .position(|x| *x == Objective::TractiveCoefficient);
        let pi = o.spec.objectives.iter().position(|x| *x == Objective::PowerMargin);
        if let (Some(ti), Some(pi)) = (ti, pi) {
            let pop: Vec<(f64, f64)> = opt
                .state
                .population
                .iter()
                .filter(|m| m.is_feasible())
                .map(|m| (-m.f[ti], -m.f[pi]))
                .collect();
            let front: Vec<(f64, f64)> = opt.front.iter().map(|p| (p.objectives[ti], p.objectives[pi])).collect();
            // The front on its own scale; beside it, the same with the seed's reported points,
            // which lie far from it.
            let panel = |title: &str, with_seed: bool| {
                let mut c = LineChart::new(title, "mean tractive coefficient (-)", "mean power margin (W)")
                    .with_series(Series::new("final population (feasible)", pop.clone(), Style::Rings))
                    .with_series(Series::new("Pareto front", front.clone(), Style::LinePoints));
                if let Ok(m) = &o.initial {
                    c = c.with_marker(Marker::new("initial", (m.tractive_coefficient(), m.power_margin_w())));
                }
                if let Some(ch) = &opt.chosen {
                    c = c.with_marker(Marker::new(
                        "chosen",
                        (ch.metrics.tractive_coefficient(), ch.metrics.power_margin_w()),
                    ));
                }
                if with_seed {
                    for p in SEED_POINTS {
                        c = c.with_marker(Marker::new(format!("{} (reported)", p.0), (p.3, p.4)));
                    }
                }
                c
            };
            let f = Figure::new(
                "Pareto front: mean tractive coefficient against mean power margin",
                2,
                vec![
                    panel("the front on its own scale", false),
                    panel("in context: with the seed's reported points", true),
                ],
            );
            out.push(("pareto", AnyChart::Figure(f)));
        }
    }

    // The projections, unless the front is the seed's two objectives the Pareto plot shows.
    let have_pareto = out.iter().any(|(n, _)| *n == "pareto");
    if let Some(opt) = &o.optimization
        && !have_pareto
        && let Some(f) = front_projections(&o.spec, &o.initial, opt)
    {
        out.push(("front_projections", AnyChart::Figure(f)));
    }
    // The seed formulation's f2 against f1, with the fitted line, whichever run it is.
    let seed_run = match (&o.optimization, &o.other) {
        (Some(opt), _) if o.spec.formulation == Formulation::Seed => Some((&o.spec, opt)),
        (_, Some(r)) if r.spec.formulation == Formulation::Seed => Some((&r.spec, &r.optimization)),
        _ => None,
    };
    if let Some((spec, opt)) = seed_run
        && let Some((slope, a, r2)) = f2_against_f1(spec, opt)
    {
        let ti = spec
            .objectives
            .iter()
            .position(|x| *x == Objective::TractiveCoefficient);
        let pi = spec.objectives.iter().position(|x| *x == Objective::PowerMargin);
        if let (Some(ti), Some(pi)) = (ti, pi) {
            let pts: Vec<(f64, f64)> = opt.front.iter().map(|p| (p.objectives[ti], p.objectives[pi])).collect();
            let (lo, hi) = pts
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| (l.min(p.0), h.max(p.0)));
            let line = vec![(lo, a + slope * lo), (hi, a + slope * hi)];
            out.push((
                "seed_f2_f1",
                AnyChart::Line(
                    LineChart::new(
                        format!("Seed formulation: f2 against f1 on its front (slope {slope:.3} W, R² {r2:.3})"),
                        "mean tractive coefficient f1 (-)",
                        "mean power margin f2 (W)",
                    )
                    .with_series(Series::new("front", pts, Style::Points))
                    .with_series(Series::new("least-squares line", line, Style::Line)),
                ),
            ));
        }
    }

    if !o.scenarios.is_empty() {
        let rovers: Vec<String> = dedup(o.scenarios.iter().map(|r| r.rover.clone()));
        let scen: Vec<String> = dedup(o.scenarios.iter().map(|r| r.scenario.clone()));
        let metric = |f: fn(&rover_physics::sim::Summary) -> f64| -> Vec<(String, Vec<f64>)> {
            rovers
                .iter()
                .map(|rv| {
                    let vals = scen
                        .iter()
                        .map(|sc| {
                            o.scenarios
                                .iter()
                                .find(|r| &r.rover == rv && &r.scenario == sc)
                                .and_then(|r| r.summary.as_ref().ok())
                                .map_or(f64::NAN, f)
                        })
                        .collect();
                    (rv.clone(), vals)
                })
                .collect()
        };
        let bar = |title: &str, y: &str, f: fn(&rover_physics::sim::Summary) -> f64| BarChart {
            title: title.into(),
            y_label: y.into(),
            categories: scen.clone(),
            groups: metric(f),
            ..BarChart::default()
        };
        out.push((
            "scenario_sinkage",
            AnyChart::Bar(bar("Maximum sinkage (seed Fig. 15)", "sinkage (mm)", |s| {
                s.sinkage_max_m * 1e3
            })),
        ));
        out.push((
            "scenario_traction",
            AnyChart::Bar(bar("Maximum tractive coefficient", "Fx/Fz (-)", |s| {
                s.tractive_coefficient_max
            })),
        ));
        out.push((
            "scenario_torque",
            AnyChart::Bar(bar("Mean wheel torque", "torque (N m)", |s| s.torque_mean_nm)),
        ));
        out.push((
            "scenario_power",
            AnyChart::Bar(bar("Power margin Pobt − Pused", "power margin (W)", |s| {
                s.power_margin_w
            })),
        ));
        // Cross-track error against the distance driven, in mm or µm as the errors are.
        let largest = o
            .scenarios
            .iter()
            .flat_map(|r| r.cross_track_m.iter().map(|e| e.1.abs()))
            .filter(|v| v.is_finite())
            .fold(0.0_f64, f64::max);
        let (scale, unit) = if largest < 1e-3 { (1e6, "µm") } else { (1e3, "mm") };
        let panels: Vec<LineChart> = scen
            .iter()
            .map(|sc| {
                let mut c = LineChart::new(
                    format!("Path following: {sc} (seed Figs. 14, 16, 17)"),
                    "distance from the start (m)",
                    format!("cross-track error ({unit})"),
                );
                let (mut lo, mut hi) = (-0.5_f64, 0.5_f64);
                for r in o.scenarios.iter().filter(|r| &r.scenario == sc) {
                    let pts: Vec<(f64, f64)> = r
                        .track_m
                        .iter()
                        .zip(&r.cross_track_m)
                        .map(|(p, e)| (p.0.hypot(p.1), e.1 * scale))
                        .collect();
                    for p in pts.iter().filter(|p| p.1.is_finite()) {
                        lo = lo.min(p.1);
                        hi = hi.max(p.1);
                    }
                    c = c.with_series(Series::new(r.rover.clone(), pts, Style::Line));
                }
                // Errors far below the unit are drawn as the flat line they are, not as
                // magnified noise: the axis spans at least one unit.
                let pad = 0.05 * (hi - lo);
                c.y_range = Some((lo - pad, hi + pad));
                c
            })
            .collect();
        out.push((
            "trajectories",
            AnyChart::Figure(Figure::new("", panels.len().min(3), panels)),
        ));
    }

    if let Some(tb) = &o.testbed {
        let mut panels = Vec::new();
        for w in SEED_TESTBED {
            let curves: Vec<_> = tb.curves.iter().filter(|c| c.wheel == w.name).collect();
            let mut sink = LineChart::new(format!("{}: sinkage", w.name), "slip (-)", "sinkage (mm)");
            let mut dp = LineChart::new(format!("{}: drawbar pull", w.name), "slip (-)", "DP/W (-)");
            let mut tq = LineChart::new(format!("{}: torque", w.name), "slip (-)", "torque (N m)");
            for c in &curves {
                let name = format!("{} model", c.model);
                sink = sink.with_series(Series::new(
                    name.clone(),
                    c.points.iter().map(|p| (p.0, p.1 * 1e3)).collect(),
                    Style::LinePoints,
                ));
                dp = dp.with_series(Series::new(
                    name.clone(),
                    c.points.iter().map(|p| (p.0, p.2)).collect(),
                    Style::LinePoints,
                ));
                tq = tq.with_series(Series::new(
                    name,
                    c.points.iter().map(|p| (p.0, p.3)).collect(),
                    Style::LinePoints,
                ));
            }
            let m = w.measured;
            if let Some(z) = m.sinkage_m {
                sink = sink.with_marker(Marker::new("measured", (m.slip, z * 1e3)));
            }
            dp = dp.with_marker(Marker::new("measured", (m.slip, m.dp_per_w)));
            tq = tq.with_marker(Marker::new("measured", (m.slip, m.torque_nm)));
            panels.extend([sink, dp, tq]);
        }
        out.push((
            "testbed",
            AnyChart::Figure(Figure::new(
                "Single-wheel testbed, KLS-1, Earth gravity (seed Figs. 19–21)",
                3,
                panels,
            )),
        ));
    }
    out
}

fn dedup(it: impl Iterator<Item = String>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for s in it {
        if !v.contains(&s) {
            v.push(s);
        }
    }
    v
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn html_table(t: &Table) -> String {
    let mut s = String::from("<table><thead><tr>");
    for c in t.columns() {
        s.push_str(&format!("<th>{}</th>", esc(&human(c))));
    }
    s.push_str("</tr></thead><tbody>");
    for r in t.rows() {
        s.push_str("<tr>");
        for c in r {
            let text = match c {
                Cell::Num(v) => fmt_num(*v),
                Cell::Int(v) => v.to_string(),
                Cell::Text(x) => esc(x),
                Cell::Empty => "–".into(),
            };
            let class = match c {
                Cell::Text(x) if x.parse::<f64>().is_err() => " class=\"t\"",
                _ => "",
            };
            s.push_str(&format!("<td{class}>{text}</td>"));
        }
        s.push_str("</tr>");
    }
    s.push_str("</tbody></table>\n");
    s
}

/// A table column's name as a reader wants it: words and the unit in brackets
/// (`power_margin_w` → "power margin (W)"); the CSV files keep the column names.
pub fn human(col: &str) -> String {
    const NAMES: [(&str, &str); 22] = [
        ("dp_per_w", "DP/W (–)"),
        ("aspect_ratio", "b/(2r) (–)"),
        ("tractive_coefficient", "tractive coefficient (–)"),
        ("tractive_coefficient_max", "largest tractive coefficient (–)"),
        ("tractive_coefficient_mean", "mean tractive coefficient (–)"),
        ("capability", "capability (–)"),
        ("std_error", "standard error"),
        ("mean_abs_elasticity", "mean |elasticity| (–)"),
        ("sinkage_max_m", "largest sinkage (m)"),
        ("max_sinkage_m", "largest sinkage (m)"),
        ("torque_mean_nm", "mean torque (N m)"),
        ("torque_max_nm", "largest torque (N m)"),
        ("power_used_mean_w", "mean power used (W)"),
        ("min_power_margin_w", "smallest power margin (W)"),
        ("power_margin_w", "mean power margin (W)"),
        ("mobility_mass_kg", "mobility mass, wheels + drives (kg)"),
        ("cross_track_max_m", "largest cross-track error (m)"),
        ("mission_distance_m", "mission distance (m)"),
        ("wall_s", "wall time (s)"),
        ("slip", "slip (–)"),
        ("drawbar_pull_n", "drawbar pull (N)"),
        ("power_used_w", "power used (W)"),
    ];
    if let Some((_, h)) = NAMES.iter().find(|(c, _)| *c == col) {
        return (*h).to_string();
    }
    const UNITS: [(&str, &str); 10] = [
        ("_m2", "m²"),
        ("_m_s2", "m/s²"),
        ("_deg", "°"),
        ("_nm", "N m"),
        ("_kg", "kg"),
        ("_mm", "mm"),
        ("_w", "W"),
        ("_n", "N"),
        ("_s", "s"),
        ("_m", "m"),
    ];
    for (suffix, unit) in UNITS {
        if let Some(base) = col.strip_suffix(suffix)
            && !base.is_empty()
        {
            return format!("{} ({unit})", base.replace('_', " "));
        }
    }
    col.replace('_', " ")
}

fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else if a >= 1e3 {
        format!("{v:.0}")
    } else if a >= 100.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    }
}

const CSS: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\
h1{font-size:1.6em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}\
table{border-collapse:collapse;margin:1em 0;font-size:.9em;display:block;overflow-x:auto;max-width:100%}td,th{border:1px solid #ccc;padding:.25em .6em;text-align:right}\
th{background:#f3f3f3}td:first-child,th:first-child,td.t{text-align:left}details{margin:1em 0}summary{cursor:pointer}.fig svg{max-width:100%;height:auto}.fig.wide{overflow-x:auto}.fig.wide svg{min-width:1050px}\
.note{background:#fff8e1;border-left:4px solid #e6a700;padding:.5em 1em}.bad{background:#fdecea;border-left:4px solid #c0392b;padding:.5em 1em}\
.good{background:#eaf6ec;border-left:4px solid #2e8b57;padding:.5em 1em}";

/// What a section says when its stage was not part of the run.
fn not_run(o: &StudyOutputs, stage: &str) -> String {
    if o.command.stages().contains(&stage) {
        format!(
            "<p>Switched off in the study file: this run of <code>rover-mdo {}</code> has no {stage}.</p>\n",
            o.command.name()
        )
    } else {
        format!(
            "<p>Not part of this run: <code>rover-mdo {}</code> runs {} only.</p>\n",
            o.command.name(),
            o.command.stages().join(", ")
        )
    }
}

/// The headline: the chosen design with the rule that chose it, beside the initial design
/// and the seed's, with the masses; then each design's numbers per driving state.
fn headline_html(o: &StudyOutputs) -> String {
    let s = &o.spec;
    let mut h = String::from("<h2>Result</h2>\n");
    let opt = o.optimization.as_ref();
    match opt.map(|x| (&x.chosen, &x.infeasible_report)) {
        Some((Some(c), _)) => {
            let on = bounds_hit(s, c);
            h.push_str(&format!(
                "<p class=\"good\"><b>Chosen wheel: radius {:.1} mm, width {:.1} mm</b> (b/(2r) {:.3}; wheels {:.3} kg, mobility mass {:.3} kg, rover {:.2} kg). Capability {:.3}, mean power margin {:+.3} W, smallest margin {:+.3} W over the {} driving states.<br>Chosen from the {} designs of the front by the rule <b>{}</b>. It lies {}.</p>\n",
                c.radius_m * 1e3,
                c.width_m * 1e3,
                c.width_m / (2.0 * c.radius_m),
                c.metrics.wheel_mass_kg,
                c.metrics.mobility_mass_kg(),
                c.metrics.rover_mass_kg,
                c.metrics.capability(),
                c.metrics.power_margin_w(),
                c.metrics.min_power_margin_w(),
                c.metrics.states.len(),
                opt.map_or(0, |x| x.front.len()),
                esc(&s.choice.describe()),
                if on.is_empty() { "inside every bound and constraint".to_string() } else { format!("on: {}", esc(&on.join("; "))) }
            ));
        }
        Some((None, Some(r))) => {
            h.push_str(&format!("<p class=\"bad\"><b>No feasible design.</b> {}</p>\n", esc(r)));
        }
        _ => h.push_str(&not_run(o, "optimization")),
    }
    let mut t = Table::new([
        "wheel",
        "from",
        "radius (mm)",
        "width (mm)",
        "capability",
        "power_margin_w",
        "mobility_mass_kg",
        "min_power_margin_w",
        "tractive_coefficient",
        "aspect_ratio",
        "wheels_kg",
        "rover_mass_kg",
        "peak wheel torque (N m)",
    ]);
    let row = |name: &str, by: &str, r: f64, b: f64, m: &DesignMetrics| -> Vec<Cell> {
        vec![
            name.into(),
            by.into(),
            Cell::Text(format!("{:.1}", r * 1e3)),
            Cell::Text(format!("{:.1}", b * 1e3)),
            m.capability().into(),
            m.power_margin_w().into(),
            m.mobility_mass_kg().into(),
            m.min_power_margin_w().into(),
            m.tractive_coefficient().into(),
            (b / (2.0 * r)).into(),
            m.wheel_mass_kg.into(),
            m.rover_mass_kg.into(),
            m.peak_torque_nm().into(),
        ]
    };
    let by = "this study";
    match &o.initial {
        Ok(m) => t.push(row("initial", by, s.initial.radius_m, s.initial.width_m, m)),
        Err(f) => {
            let mut r: Vec<Cell> = vec![
                "initial".into(),
                by.into(),
                Cell::Text(format!("{:.1}", s.initial.radius_m * 1e3)),
                Cell::Text(format!("{:.1}", s.initial.width_m * 1e3)),
            ];
            r.push(format!("infeasible in {}: {}", f.state, f.error).into());
            r.extend((0..8).map(|_| Cell::Empty));
            t.push(r);
        }
    }
    if let Some(c) = opt.and_then(|x| x.chosen.as_ref()) {
        t.push(row("chosen", by, c.radius_m, c.width_m, &c.metrics));
    }
    for w in o.seed_wheels.iter().filter(|w| w.name == "seed optimal") {
        if let Some((_, Ok(m))) = w.by_formulation.iter().find(|(f, _)| *f == s.formulation) {
            t.push(row(
                &w.name,
                "this study, quasi-static",
                w.design.radius_m,
                w.design.width_m,
                m,
            ));
        }
    }
    for p in SEED_POINTS {
        let mut r: Vec<Cell> = vec![
            p.0.into(),
            "the seed's paper".into(),
            Cell::Text(format!("{:.1}", p.1 * 1e3)),
            Cell::Text(format!("{:.1}", p.2 * 1e3)),
            Cell::Empty,
            p.4.into(),
            Cell::Empty,
            Cell::Empty,
            p.3.into(),
            (p.2 / (2.0 * p.1)).into(),
        ];
        r.extend((0..3).map(|_| Cell::Empty));
        t.push(r);
    }
    h.push_str(&html_table(&t));
    h.push_str("<p>Capability: the drawbar-pull coefficient at slip 0.2 net of the slope, (ΣFx(0.2) − m g sin θ)/ΣFz. Tractive coefficient: ΣFx/ΣFz at slip 0.2. Power margin: power obtained − (avionics + drive power) per state. Mobility mass: the four wheels and their drives. Every number is under the <b>{}</b> formulation except the seed's reported ones. <i>seed optimal</i> is the wheel the seed reports as its optimum (r 0.06 m, b 0.10 m); <i>chosen</i> is this study's.</p>\n".replace("{}", s.formulation.name()).as_str());
    // Per state, initial and chosen.
    let mut designs: Vec<(&str, &DesignMetrics)> = Vec::new();
    if let Ok(m) = &o.initial {
        designs.push(("initial", m));
    }
    if let Some(c) = opt.and_then(|x| x.chosen.as_ref()) {
        designs.push(("chosen", &c.metrics));
    }
    if !designs.is_empty() {
        h.push_str("<h3>Per driving state</h3>\n");
        let mut t = Table::new([
            "state",
            "wheel",
            "slip",
            "slip angle (°)",
            "largest sinkage (mm)",
            "mean torque (N m)",
            "drive_power_w",
            "power_used_w",
            "power_obtained_w",
            "power margin (W)",
            "drive fraction (–)",
            "distance",
            "capability",
            "tractive_coefficient",
        ]);
        for (k, st) in s.states.iter().enumerate() {
            for (name, m) in &designs {
                if let Some(x) = m.states.get(k) {
                    t.push(vec![
                        st.name.as_str().into(),
                        (*name).into(),
                        x.slip.into(),
                        x.slip_angle_rad.to_degrees().into(),
                        (x.max_sinkage_m * 1e3).into(),
                        x.mean_torque_nm.into(),
                        x.drive_power_w.into(),
                        x.power_used_w.into(),
                        x.power_obtained_w.into(),
                        x.power_margin_w.into(),
                        x.drive_fraction.into(),
                        x.distance_limit.into(),
                        x.capability.into(),
                        x.tractive_coefficient.into(),
                    ]);
                }
            }
        }
        h.push_str(&html_table(&t));
    }
    h
}

/// `report.html`: self-contained, with every plot as inline SVG.
pub fn report_html(o: &StudyOutputs) -> Result<String> {
    let s = &o.spec;
    let tabs = tables(o);
    let tab = |name: &str| {
        tabs.iter()
            .find(|(n, _)| *n == name)
            .map(|(_, t)| html_table(t))
            .unwrap_or_default()
    };
    let mut figs = std::collections::HashMap::new();
    for (name, chart) in figures(o) {
        // Figures of several panels keep a readable width and scroll in their box on a
        // narrow window; single charts scale to the page.
        let class = if matches!(chart, AnyChart::Figure(_)) {
            "fig wide"
        } else {
            "fig"
        };
        figs.insert(name, (class, chart.to_svg()?));
    }
    let fig = |name: &str| {
        figs.get(name)
            .map(|(class, svg)| format!("<div class=\"{class}\">{}</div>\n", strip_xml_header(svg)))
            .unwrap_or_default()
    };
    let mut h = String::new();
    h.push_str(&format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{CSS}</style></head><body>\n",
        esc(&s.name)
    ));
    h.push_str(&format!("<h1>{}</h1>\n<p>Study file: <code>{}</code>. Seed {}, {} worker thread(s). Soil {}. <b>{}</b> formulation, optimization at <b>{}</b> fidelity. Run <code>{}</code> of <code>rover-mdo {}</code>: {}.</p>\n",
        esc(&s.name), esc(&o.source), s.seed, o.threads, esc(&s.soil_name), s.formulation.name(), s.optimization_fidelity.name(), esc(&o.run_id), o.command.name(), o.command.stages().join(", ")));

    h.push_str(&headline_html(o));
    h.push_str(
        "<p class=\"note\">Why the numbers differ from the seed's: with the seed's stated 0.1 m² panel at η 0.27 the mean power \
        over the daylight at 44° N is about 17 W; the seed gives no avionics power, and 14 W is the value its +1.919 W margin of \
        the initial wheel implies (17.05 W − 1.07 W of motor power − 1.919 W). The seed's rover, panel and driving states (its \
        Figs. 7 and 9) are not in its text, and these are our assumptions (below). The tractive coefficients depend on the \
        soil reading of Table 1 and on the contact model (docs/model.md §2–§3); the seed's optimal wheel lies outside its own b/(2r) band, so it \
        can't be on our front.</p>\n",
    );

    h.push_str(&formulations_html(o, &fig));

    h.push_str("<h2>Site power</h2>\n<p>Mean power obtained over the mission's daylight, with the rover's attitude in each driving state.</p>\n");
    h.push_str(&tab("power_by_state.csv"));
    h.push_str(&fig("power"));

    h.push_str("<h2>Sensitivity</h2>\n");
    if let Some(se) = &o.sensitivity {
        h.push_str(&format!("<p>One-at-a-time elasticities at the initial wheel with lugs (seed §4.2), and Morris elementary effects; {} designs evaluated, {} design–state pairs infeasible (buried wheels), reported and left out.</p>\n", se.evaluations, se.infeasible_points));
        h.push_str(&tab("sensitivity_ranking.csv"));
        h.push_str(&fig("sensitivity"));
        h.push_str("<h3>Elasticities per state</h3>\n");
        h.push_str(&tab("sensitivity_elasticity.csv"));
        if !se.morris.is_empty() {
            h.push_str("<h3>Morris μ* per state</h3>\n");
            h.push_str(&tab("sensitivity_morris.csv"));
        }
    } else {
        h.push_str(&not_run(o, "sensitivity"));
    }

    h.push_str("<h2>Pareto front</h2>\n");
    if let Some(opt) = &o.optimization {
        h.push_str(&format!(
            "<p>NSGA-II, population {}, {} generations ({} evaluations), SBX p {} η {}, PM p {} η {}; constraints: {}.</p>\n",
            opt.state.params.pop_size,
            opt.state.generation,
            opt.state.n_eval,
            opt.state.params.sbx_prob,
            opt.state.params.sbx_eta,
            opt.state.params.pm_prob_var_for(2),
            opt.state.params.pm_eta,
            esc(&s.constraints.iter().map(|c| c.describe()).collect::<Vec<_>>().join("; "))
        ));
        h.push_str(&format!("<p>Chosen by the rule {}.</p>\n", esc(&s.choice.describe())));
        h.push_str(&format!("<p>{}</p>\n", esc(&provenance(s))));
        h.push_str(&fig("front_projections"));
        h.push_str(&fig("pareto"));
        h.push_str(&format!(
            "<details><summary>The front's {} designs (pareto_front.csv)</summary>\n{}</details>\n",
            opt.front.len(),
            tab("pareto_front.csv")
        ));
    } else {
        h.push_str(&not_run(o, "optimization"));
    }

    h.push_str("<h2>Scenarios</h2>\n");
    if o.scenarios.is_empty() {
        h.push_str(&not_run(o, "scenarios"));
    } else {
        h.push_str(&format!(
            "<p>The multibody simulator, {} s of rover time per run at dt {} s, slip 0.2 at 0.05 m/s (seed §5.1).</p>\n",
            s.scenarios.duration_s, s.scenarios.dt_s
        ));
        for n in [
            "scenario_sinkage",
            "scenario_traction",
            "scenario_torque",
            "scenario_power",
            "trajectories",
        ] {
            h.push_str(&fig(n));
        }
        h.push_str(&tab("scenarios.csv"));
        for r in &s.scenarios.rovers {
            if !r.note.is_empty() {
                h.push_str(&format!("<p>{}: {}</p>\n", esc(&r.name), esc(&r.note)));
            }
        }
    }

    h.push_str("<h2>Testbed verification</h2>\n");
    if let Some(tb) = &o.testbed {
        h.push_str(&format!(
            "<p>The seed's three wheels on KLS-1 at Earth gravity, base model and model calibrated to {}.</p>\n",
            esc(&s.testbed.data_source)
        ));
        h.push_str(&fig("testbed"));
        if let Some(cal) = &tb.calibration {
            h.push_str("<h3>Calibration: error before and after</h3>\n");
            h.push_str(&calibration_errors_html(cal));
            let mut t = Table::new(["parameter", "value", "std_error"]);
            for p in &cal.fit.params {
                t.push(vec![p.name.as_str().into(), p.value.into(), p.std_error.into()]);
            }
            h.push_str(&html_table(&t));
            h.push_str(&format!("<p>{} degrees of freedom.</p>\n", cal.fit.dof));
            for w in &cal.warnings {
                h.push_str(&format!("<p class=\"note\">{}</p>\n", esc(w)));
            }
        }
    } else {
        h.push_str(&not_run(o, "testbed"));
    }

    h.push_str("<h2>Assumptions</h2>\n<ul>\n");
    let p = &s.platform;
    for a in [
        format!(
            "Reference rover (seed Fig. 7 is not in the text): {} kg with the initial wheels and drives, wheelbase {} m, track {} m, centre of mass {} m above the ground, 4 driven wheels on a passive differential rocker, motor efficiency {} (seed formulation), avionics {} W (back-solved from the seed's +1.919 W margin of its initial wheel).",
            p.mass_kg, p.wheelbase_m, p.track_m, p.cg_height_m, p.motor_efficiency, p.avionics_w
        ),
        match s.drive.model {
            rover_design::study::DriveModel::Gearmotor(g) => format!(
                "Drive (operating-point formulation): DC gearmotor, R {} Ω, kt {} N m/A, I0 {} A, N {}, ηg {}, rated {} N m, limit {} N m (a 22 mm ironless DC motor on a three-stage 26 mm planetary gearhead); drive mass law {}.",
                g.resistance_ohm,
                g.torque_constant_nm_a,
                g.no_load_current_a,
                g.gear_ratio,
                g.gear_efficiency,
                g.rated_torque_nm,
                g.max_torque_nm,
                s.drive.mass.name()
            ),
            rover_design::study::DriveModel::Fixed { efficiency } => {
                format!("Drive: constant efficiency {efficiency}.")
            }
        },
        format!(
            "Panel {} m² at η {}, mount {}; mission daylight {} days.",
            s.solar.panel.area_m2(),
            s.solar.panel.efficiency(),
            s.solar.panel.mount().label(),
            s.solar.mission_daylight_s / 86400.0
        ),
        format!(
            "Driving states (seed Fig. 9 is not in the text): {}.",
            s.states
                .iter()
                .map(|x| format!(
                    "{} (slope {:.1}°, side {:.1}°, heading {:.0}°)",
                    x.name,
                    x.slope_rad.to_degrees(),
                    x.side_slope_rad.to_degrees(),
                    x.heading_rad.to_degrees()
                ))
                .collect::<Vec<_>>()
                .join("; ")
        ),
        "Rover-2 is not in the text: r 0.10 m, b 0.08 m (docs/model.md §6).".to_string(),
        "Sensitivity lugs: 16 lugs 3 mm high and 2 mm wide on the initial wheel (the seed gives none).".to_string(),
    ] {
        h.push_str(&format!("<li>{}</li>\n", esc(&a)));
    }
    h.push_str("</ul>\n<h2>Seed inconsistencies (docs/model.md §7)</h2>\n<ol>\n");
    for a in [
        "Eq. 2 (azimuth) has a sign error; the corrected azimuth is used.",
        "Table 1's keq unit and prefix can't both be right; the KLS-1 preset records the reading used.",
        "The reported optimum (r 0.06, b 0.10) has b/(2r) = 0.833, outside the printed band 0.438–0.75; the band is kept as printed.",
        "Fig. 22's maximum matches an Earth-orbit distance factor, not the Moon's.",
        "Eq. 19 writes ρ where the unit weight ρg belongs.",
        "Figures 7 and 9 and rover-2 are not in the text, so the reference rover, the driving states and rover-2 are assumptions.",
    ] {
        h.push_str(&format!("<li>{}</li>\n", esc(a)));
    }
    h.push_str("</ol>\n<h2>Timings</h2>\n");
    let mut t = Table::new(["stage", "wall_s"]);
    for (k, v) in &o.timings_s {
        t.push(vec![k.as_str().into(), (*v).into()]);
    }
    h.push_str(&html_table(&t));
    h.push_str("</body></html>\n");
    Ok(h)
}

/// The calibration's errors before and after, each RMSE in its quantity's unit and the
/// relative errors in per cent (the CSV keeps SI values and fractions).
fn calibration_errors_html(cal: &CalibrationReport) -> String {
    let mut t = Table::new([
        "quantity",
        "points",
        "RMSE before",
        "RMSE after",
        "mean relative error before (%)",
        "mean relative error after (%)",
    ]);
    for (b, a) in cal.before.iter().zip(&cal.after) {
        let (scale, unit) = match b.quantity.unit() {
            "m" => (1e3, "mm"),
            u => (1.0, u),
        };
        let name = b.quantity.name();
        let name = name.rsplit_once('_').map_or(name, |x| x.0).replace('_', " ");
        t.push(vec![
            name.into(),
            b.points.into(),
            format!("{} {unit}", fmt_num(b.rmse * scale)).into(),
            format!("{} {unit}", fmt_num(a.rmse * scale)).into(),
            (b.mean_relative_error * 100.0).into(),
            (a.mean_relative_error * 100.0).into(),
        ]);
    }
    html_table(&t)
}

fn strip_xml_header(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(i) => &svg[i..],
        None => svg,
    }
}

/// Write every output into `dir`: the CSVs, `population.csv` (the `nsga-front-csv/1` format of docs/nsga2.md),
/// `summary.json`, the figures as SVG under `plots/`, and `report.html`. Returns the files
/// written. They replace the previous run's as a whole: written into a staging folder
/// inside `dir` and swapped in ([`super::outdir::Staging`]).
pub fn write_outputs(dir: &Path, o: &StudyOutputs, optimization_wall_s: f64) -> Result<Vec<PathBuf>> {
    let staging = super::outdir::Staging::begin(dir)?;
    let dir = staging.path();
    let mut written = Vec::new();
    crate::confine::create_dir_all(&dir.join("plots")).map_err(|source| crate::IoError::File {
        path: dir.join("plots"),
        source,
    })?;
    for (name, t) in tables(o) {
        let p = dir.join(name);
        write_file(&p, t.to_csv().as_bytes())?;
        written.push(p);
    }
    if let Some(opt) = &o.optimization {
        let p = dir.join("population.csv");
        write_file(
            &p,
            RunFile::from_state(&opt.state, optimization_wall_s).to_csv().as_bytes(),
        )?;
        written.push(p);
    }
    for (name, chart) in figures(o) {
        let p = dir.join("plots").join(format!("{name}.svg"));
        chart.save(&p)?;
        written.push(p);
    }
    let p = dir.join("summary.json");
    let mut js = serde_json::to_string_pretty(&summary_json(o)).unwrap_or_default();
    js.push('\n');
    write_file(&p, js.as_bytes())?;
    written.push(p);
    let p = dir.join("report.html");
    write_file(&p, report_html(o)?.as_bytes())?;
    written.push(p);
    staging.commit(o.command, &o.run_id, &written)
}

/// Which run each quantity of the optimization comes from.
pub fn provenance(s: &StudySpec) -> String {
    use rover_design::study::Fidelity;
    match (s.formulation, s.optimization_fidelity) {
        (Formulation::Seed, Fidelity::QuasiStatic) => "Every quantity from the wheel load equilibrium at the fixed slip 0.2 on each state's plane.".into(),
        (Formulation::Seed, Fidelity::Dynamic) => "Every quantity from one simulator run per state with the wheels held at slip 0.2 and the speed held by a drawbar load.".into(),
        (Formulation::OperatingPoint, Fidelity::QuasiStatic) => "Power, slip, slip angle, sinkage and torque at each state's balancing operating point; capability from the same loads at slip 0.2; the mass closed over the peak torque.".into(),
        (Formulation::OperatingPoint, Fidelity::Dynamic) => "The mass closed quasi-statically; then per state two simulator runs of that rover: the free run at the commanded speed gives the power (the gearmotor on each wheel's speed and motor torque), slip, slip angle, sinkage and torque; the slip-hold run at 0.2 gives the tractive coefficient and the capability.".into(),
    }
}

fn metrics_row(label: &str, f: Formulation, m: &DesignMetrics, r: f64, b: f64) -> Vec<Cell> {
    let mean = |g: fn(&rover_design::study::StateMetrics) -> f64| {
        m.states.iter().map(g).sum::<f64>() / m.states.len().max(1) as f64
    };
    let limits: Vec<&str> = dedup(m.states.iter().map(|s| s.distance_limit.to_string()))
        .into_iter()
        .map(|s| match s.as_str() {
            "full daylight" => "full daylight",
            "power-limited" => "power-limited",
            _ => "avionics exceed supply",
        })
        .collect();
    vec![
        label.into(),
        f.name().into(),
        r.into(),
        b.into(),
        m.tractive_coefficient().into(),
        m.capability().into(),
        m.power_margin_w().into(),
        m.min_power_margin_w().into(),
        mean(|s| s.drive_power_w).into(),
        format!(
            "{:.4} – {:.4}",
            m.states.iter().map(|s| s.slip).fold(f64::INFINITY, f64::min),
            m.states.iter().map(|s| s.slip).fold(f64::NEG_INFINITY, f64::max)
        )
        .into(),
        m.mobility_mass_kg().into(),
        m.rover_mass_kg.into(),
        m.mission_distance_m().into(),
        limits.join(", ").into(),
    ]
}

const METRIC_COLUMNS: [&str; 14] = [
    "design",
    "formulation",
    "radius_m",
    "width_m",
    "tractive_coefficient",
    "capability",
    "power_margin_w",
    "min_power_margin_w",
    "drive_power_w",
    "slip (min – max)",
    "mobility_mass_kg",
    "rover_mass_kg",
    "mission_distance_m",
    "distance",
];

/// The side-by-side section: both formulations' chosen designs, their fronts' extents and
/// the bounds they lie on, the seed formulation's f2 against f1, and the seed's wheels
/// under both.
fn formulations_html(o: &StudyOutputs, fig: &dyn Fn(&str) -> String) -> String {
    let mut h = String::from("<h2>Formulations side by side</h2>\n");
    h.push_str(&format!(
        "<p>This study ran the <b>{}</b> formulation{}. <i>seed</i>: every state at the fixed slip 0.2 with the speed held by a drawbar load, {} kg whatever the wheels, a constant motor efficiency {}; its power margin is then nearly a linear function of its traction. <i>operating-point</i>: each state at the slip (on the side slope the slip angle) that balances the rover's own weight on the slope, the drive power of the DC gearmotor there, the rover's mass the platform's fixed mass plus the design's wheels and drives; capability is the drawbar-pull coefficient at slip 0.2 net of the slope.</p>\n",
        o.spec.formulation.name(),
        if o.other.is_some() { "; the other one is shown beside it, at quasi-static fidelity" } else { "" },
        o.spec.platform.mass_kg,
        o.spec.platform.motor_efficiency
    ));
    let mut runs: Vec<(
        &StudySpec,
        &std::result::Result<DesignMetrics, DesignFailure>,
        &Optimization,
    )> = Vec::new();
    if let Some(opt) = &o.optimization {
        runs.push((&o.spec, &o.initial, opt));
    }
    if let Some(r) = &o.other {
        runs.push((&r.spec, &r.initial, &r.optimization));
    }
    let mut t = Table::new(METRIC_COLUMNS);
    for (spec, initial, opt) in &runs {
        if let Ok(m) = initial {
            t.push(metrics_row(
                "initial",
                spec.formulation,
                m,
                spec.initial.radius_m,
                spec.initial.width_m,
            ));
        }
        if let Some(c) = &opt.chosen {
            t.push(metrics_row(
                "chosen",
                spec.formulation,
                &c.metrics,
                c.radius_m,
                c.width_m,
            ));
        }
    }
    h.push_str(&html_table(&t));
    let mut t = Table::new([
        "formulation",
        "objectives",
        "rule",
        "front size",
        "front extent",
        "chosen design lies on",
    ]);
    for (spec, _, opt) in &runs {
        let extent = front_extent(spec, opt)
            .iter()
            .map(|(n, lo, hi)| format!("{n} {} … {}", fmt_num(*lo), fmt_num(*hi)))
            .collect::<Vec<_>>()
            .join("; ");
        let on = opt.chosen.as_ref().map_or("no feasible design".to_string(), |c| {
            let b = bounds_hit(spec, c);
            if b.is_empty() {
                "no bound (interior)".to_string()
            } else {
                b.join("; ")
            }
        });
        t.push(vec![
            spec.formulation.name().into(),
            spec.objectives
                .iter()
                .map(|x| x.name())
                .collect::<Vec<_>>()
                .join(", ")
                .into(),
            spec.choice.describe().into(),
            opt.front.len().into(),
            extent.into(),
            on.into(),
        ]);
    }
    h.push_str(&html_table(&t));
    for (spec, _, opt) in &runs {
        if spec.formulation == Formulation::Seed
            && let Some((slope, _, r2)) = f2_against_f1(spec, opt)
        {
            h.push_str(&format!(
                "<p class=\"note\">Seed formulation: over its front of {} designs, f2 (mean power margin) against f1 (mean tractive coefficient) has the least-squares slope <b>{:.4} W</b> per unit of f1 and R² = <b>{:.4}</b>: the power margin is nearly a linear function of the traction, so the front is no real trade-off.</p>\n",
                opt.front.len(),
                slope,
                r2
            ));
        }
    }
    h.push_str(&fig("seed_f2_f1"));
    if !o.seed_wheels.is_empty() {
        h.push_str("<h3>The seed's wheels under both formulations</h3>\n<p>The seed's initial wheel (r 0.045 m, b 0.06 m) and its reported optimal wheel (r 0.06 m, b 0.10 m), each evaluated quasi-statically under both formulations. The distance column says what sets the drive fraction clamp((Pobt − Pavionics)/Pdrive, 0, 1) in the states.</p>\n");
        let mut t = Table::new(METRIC_COLUMNS);
        for w in &o.seed_wheels {
            for (f, m) in &w.by_formulation {
                match m {
                    Ok(m) => t.push(metrics_row(&w.name, *f, m, w.design.radius_m, w.design.width_m)),
                    Err(e) => {
                        let mut row: Vec<Cell> = vec![
                            w.name.as_str().into(),
                            f.name().into(),
                            w.design.radius_m.into(),
                            w.design.width_m.into(),
                        ];
                        row.extend((0..9).map(|_| Cell::Empty));
                        row.push(format!("infeasible in {}: {}", e.state, e.error).into());
                        t.push(row);
                    }
                }
            }
        }
        h.push_str(&html_table(&t));
    }
    h
}
