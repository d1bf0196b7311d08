//! A wheel design evaluated over the study's driving states, at either fidelity, and turned
//! into objectives and constraints (seed eqs. 23–24, docs/model.md §5).

use super::evaluate::{EvalContext, power_obtained};
use super::platform::{DrivingState, Platform, WheelDesign};
use super::spec::{Constraint, Fidelity, Objective, StudySpec, SunModel};
use crate::error::Result;
use rover_physics::PhysicsError;
use rover_physics::rover::RoverParams;
use rover_physics::sim::{self, Path, Plane, Scenario, Sun};
use rover_physics::wheel::WheelTerrain;

/// One design in one state, whatever the fidelity.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StateMetrics {
    /// Tractive coefficient ΣFx/ΣFz \[-\].
    pub tractive_coefficient: f64,
    /// Power consumed \[W\].
    pub power_used_w: f64,
    /// Mean power obtained over the mission daylight with the state's attitude \[W\].
    pub power_obtained_w: f64,
    /// Pobt − Pused \[W\].
    pub power_margin_w: f64,
    /// Largest wheel sinkage \[m\].
    pub max_sinkage_m: f64,
    /// Mean wheel torque \[N m\].
    pub mean_torque_nm: f64,
    /// Distance reachable over the mission daylight: v × daylight × min(1, Pobt/Pused) \[m\].
    pub mission_distance_m: f64,
}

/// A design over all the states.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct DesignMetrics {
    /// Per state, in the study's order.
    pub states: Vec<StateMetrics>,
    /// Mass of the wheels \[kg\].
    pub wheel_mass_kg: f64,
}

impl DesignMetrics {
    fn mean(&self, f: impl Fn(&StateMetrics) -> f64) -> f64 {
        self.states.iter().map(f).sum::<f64>() / self.states.len() as f64
    }
    /// Mean tractive coefficient over the states (seed eq. 23's f1, sign flipped).
    pub fn tractive_coefficient(&self) -> f64 {
        self.mean(|s| s.tractive_coefficient)
    }
    /// Mean power margin over the states \[W\] (seed eq. 23's f2, sign flipped).
    pub fn power_margin_w(&self) -> f64 {
        self.mean(|s| s.power_margin_w)
    }
    /// Smallest power margin of any state \[W\].
    pub fn min_power_margin_w(&self) -> f64 {
        self.states
            .iter()
            .map(|s| s.power_margin_w)
            .fold(f64::INFINITY, f64::min)
    }
    /// Largest sinkage of any state \[m\].
    pub fn max_sinkage_m(&self) -> f64 {
        self.states.iter().map(|s| s.max_sinkage_m).fold(0.0, f64::max)
    }
    /// Mean reachable distance \[m\].
    pub fn mission_distance_m(&self) -> f64 {
        self.mean(|s| s.mission_distance_m)
    }
    /// The value of an objective in its natural sign (maximised ones positive).
    pub fn value(&self, o: Objective) -> f64 {
        match o {
            Objective::TractiveCoefficient => self.tractive_coefficient(),
            Objective::PowerMargin => self.power_margin_w(),
            Objective::MaxSinkage => self.max_sinkage_m(),
            Objective::WheelMass => self.wheel_mass_kg,
            Objective::MissionDistance => self.mission_distance_m(),
        }
    }
}

/// Why a design has no metrics: the first state where the model failed.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignFailure {
    /// The state's name.
    pub state: String,
    /// How many states failed.
    pub failed_states: usize,
    /// The model's error there (a buried wheel, for one).
    pub error: PhysicsError,
}

/// Evaluates designs for a study at one fidelity; cheap to share between threads.
#[derive(Debug, Clone)]
pub struct DesignEvaluator {
    /// The quasi-static context (platform, soil, states, power obtained per state).
    pub ctx: EvalContext,
    fidelity: Fidelity,
    spec_dynamic: Option<DynamicSettings>,
    wheel_mass: super::spec::WheelMass,
    speed_m_s: Vec<f64>,
}

#[derive(Debug, Clone)]
struct DynamicSettings {
    scenarios: Vec<(Scenario, Plane)>,
    panel: rover_physics::solar::Panel,
}

/// The sim's rover for a platform, a wheel and a panel: the platform's mass, wheelbase,
/// track, centre of mass (its height over the ground less the wheel radius, above the wheel
/// centres), drive train and avionics; the reference rover's chassis box, rockers and wheel
/// masses.
pub fn rover_params(
    platform: &Platform,
    panel: rover_physics::solar::Panel,
    design: &WheelDesign,
) -> std::result::Result<RoverParams, PhysicsError> {
    let wheel = design.geometry()?;
    let mut p = RoverParams::with_wheel(wheel);
    p.name = "study".into();
    p.mass_kg = platform.mass_kg;
    p.wheelbase_m = platform.wheelbase_m;
    p.track_m = platform.track_m;
    p.com_m = [
        platform.cg_forward_m,
        0.0,
        platform.cg_height_m - wheel.outer_radius_m(),
    ];
    p.motor_efficiency = platform.motor_efficiency;
    p.avionics_power_w = platform.avionics_w;
    p.regenerative_braking = platform.regenerative_braking;
    p.panel = panel;
    Ok(p)
}

/// The plane and the straight path of a driving state: the ground rises ahead by the
/// state's slope and to the left by its side slope (right side down), and the rover drives
/// along its heading (from north, clockwise).
pub fn ground_for_state(state: &DrivingState) -> std::result::Result<(Plane, Path), PhysicsError> {
    let (sh, ch) = state.heading_rad.sin_cos();
    // Unit vectors in (east, north): forward and left of the heading.
    let fwd = (sh, ch);
    let left = (-ch, sh);
    let (ts, tp) = (state.slope_rad.tan(), state.side_slope_rad.tan());
    let g = (ts * fwd.0 + tp * left.0, ts * fwd.1 + tp * left.1);
    let mag = g.0.hypot(g.1);
    let plane = if mag == 0.0 {
        Plane::flat()
    } else {
        Plane::inclined(mag.atan(), g.0.atan2(g.1))?
    };
    let yaw = std::f64::consts::FRAC_PI_2 - state.heading_rad;
    let path = Path::straight([0.0, 0.0], yaw, 1000.0)?;
    Ok((plane, path))
}

/// A sim scenario for a driving state of a study.
pub fn scenario_for_state(
    spec: &StudySpec,
    state: &DrivingState,
    duration_s: f64,
    dt_s: f64,
) -> std::result::Result<(Scenario, Plane), PhysicsError> {
    let (plane, path) = ground_for_state(state)?;
    let sc = Scenario {
        name: state.name.clone(),
        duration_s,
        dt_s,
        gravity_m_s2: spec.platform.gravity_m_s2,
        drive: sim::Drive::Slip {
            slip: state.slip,
            speed_m_s: state.speed_m_s,
        },
        path,
        controller: sim::PurePursuit::default(),
        site: spec.solar.site,
        start_tt_s: spec.solar.start_tt_s,
        sun: match spec.solar.sun {
            SunModel::Seed(m) => Sun::MeanMotion(m),
            SunModel::Ephemeris(m) => Sun::Ephemeris(m),
        },
        mission_daylight_s: spec.solar.mission_daylight_s,
        settle_s: (0.3 * duration_s).min(20.0),
        output_every_s: 1.0f64.max(dt_s),
        integrator: sim::Integrator::default(),
    };
    Ok((sc, plane))
}

impl DesignEvaluator {
    /// Set up the evaluation of a study at `fidelity`: the power obtained in each state is
    /// computed once here.
    pub fn new(spec: &StudySpec, fidelity: Fidelity) -> Result<DesignEvaluator> {
        let mut power = Vec::with_capacity(spec.states.len());
        for s in &spec.states {
            let (p, _) = power_obtained(
                spec.solar.sun.model(),
                spec.solar.site,
                spec.solar.panel,
                s,
                spec.solar.start_tt_s,
                spec.solar.step_s,
            )?;
            power.push(p);
        }
        let ctx = EvalContext {
            platform: spec.platform.clone(),
            soil: spec.soil.clone(),
            contact: spec.contact,
            states: spec.states.clone(),
            power_obtained_w: power,
            mission_daylight_s: spec.solar.mission_daylight_s,
        };
        let spec_dynamic = match fidelity {
            Fidelity::QuasiStatic => None,
            Fidelity::Dynamic => Some(DynamicSettings {
                scenarios: spec
                    .states
                    .iter()
                    .map(|s| scenario_for_state(spec, s, spec.dynamic_duration_s, spec.dynamic_dt_s))
                    .collect::<std::result::Result<_, _>>()?,
                panel: spec.solar.panel,
            }),
        };
        Ok(DesignEvaluator {
            ctx,
            fidelity,
            spec_dynamic,
            wheel_mass: spec.wheel_mass,
            speed_m_s: spec.states.iter().map(|s| s.speed_m_s).collect(),
        })
    }

    /// The fidelity.
    pub fn fidelity(&self) -> Fidelity {
        self.fidelity
    }

    /// Evaluate a design in every state.
    pub fn evaluate(&self, design: &WheelDesign) -> std::result::Result<DesignMetrics, DesignFailure> {
        let n = self.ctx.states.len();
        let mut states = Vec::with_capacity(n);
        let mut first: Option<(usize, PhysicsError)> = None;
        let mut failed = 0;
        for k in 0..n {
            match self.state(design, k) {
                Ok(m) => states.push(m),
                Err(e) => {
                    failed += 1;
                    if first.is_none() {
                        first = Some((k, e));
                    }
                }
            }
        }
        if let Some((k, error)) = first {
            return Err(DesignFailure {
                state: self.ctx.states[k].name.clone(),
                failed_states: failed,
                error,
            });
        }
        Ok(DesignMetrics {
            states,
            wheel_mass_kg: self.ctx.platform.wheel_count as f64 * self.wheel_mass.of(design),
        })
    }

    fn state(&self, design: &WheelDesign, k: usize) -> std::result::Result<StateMetrics, PhysicsError> {
        let distance = |pobt: f64, pused: f64| {
            let fraction = if pused > 0.0 { (pobt / pused).min(1.0) } else { 1.0 };
            self.speed_m_s[k] * self.ctx.mission_daylight_s * fraction.max(0.0)
        };
        match &self.spec_dynamic {
            None => {
                let e = self.ctx.evaluate_state(design, k)?;
                Ok(StateMetrics {
                    tractive_coefficient: e.tractive_coefficient,
                    power_used_w: e.power_used_w,
                    power_obtained_w: e.power_obtained_w,
                    power_margin_w: e.power_margin_w,
                    max_sinkage_m: e.max_sinkage_m,
                    mean_torque_nm: e.mean_torque_nm,
                    mission_distance_m: distance(e.power_obtained_w, e.power_used_w),
                })
            }
            Some(d) => {
                let rover = rover_params(&self.ctx.platform, d.panel, design)?.build()?;
                let (sc, plane) = &d.scenarios[k];
                let wt = WheelTerrain::new(
                    rover.params().wheel,
                    self.ctx.soil.clone(),
                    self.ctx.contact,
                    sc.gravity_m_s2,
                )?;
                let s = sim::simulate(&rover, &wt, plane, sc, &mut |_| {})?.summary;
                Ok(StateMetrics {
                    tractive_coefficient: s.tractive_coefficient_mean,
                    power_used_w: s.power_used_mean_w,
                    power_obtained_w: s.mission_power_obtained_mean_w,
                    power_margin_w: s.power_margin_w,
                    max_sinkage_m: s.sinkage_max_m,
                    mean_torque_nm: s.torque_mean_nm,
                    mission_distance_m: distance(s.mission_power_obtained_mean_w, s.power_used_mean_w),
                })
            }
        }
    }
}

/// Number of constraint rows of a study: its constraints plus the one that the wheels carry
/// the rover in every state.
pub fn constraint_rows(constraints: &[Constraint]) -> usize {
    1 + constraints.iter().map(Constraint::rows).sum::<usize>()
}

/// Objectives (minimised) and constraints (g ≤ 0) of a design. The first constraint row is
/// the number of states where the wheels can't carry the rover (0 when they can); an
/// unevaluable design then has zero objectives, which NSGA-II's constrained domination
/// never compares with a feasible design's.
pub fn objectives_and_constraints(
    objectives: &[Objective],
    constraints: &[Constraint],
    design: &WheelDesign,
    metrics: &std::result::Result<DesignMetrics, DesignFailure>,
    f: &mut [f64],
    g: &mut [f64],
) {
    let ar = design.aspect_ratio();
    let mut rows = g.iter_mut();
    let mut push = |v: f64| {
        if let Some(r) = rows.next() {
            *r = v;
        }
    };
    match metrics {
        Err(fail) => {
            f.iter_mut().for_each(|v| *v = 0.0);
            push(fail.failed_states as f64);
            for c in constraints {
                match *c {
                    Constraint::AspectRatio { min, max } => {
                        push(min - ar);
                        push(ar - max);
                    }
                    _ => push(0.0),
                }
            }
        }
        Ok(m) => {
            for (fi, o) in f.iter_mut().zip(objectives) {
                let v = m.value(*o);
                *fi = if o.maximised() { -v } else { v };
            }
            push(0.0);
            for c in constraints {
                match *c {
                    Constraint::AspectRatio { min, max } => {
                        push(min - ar);
                        push(ar - max);
                    }
                    Constraint::MinPowerMargin { min_w } => push(min_w - m.min_power_margin_w()),
                    Constraint::MaxSinkage { max_m } => push(m.max_sinkage_m() - max_m),
                    Constraint::MaxWheelMass { max_kg } => push(m.wheel_mass_kg - max_kg),
                }
            }
        }
    }
}

/// Panel power over one solar day from the mission start with the attitude of a driving
/// state: (hours from the start, W), sampled every `spec.solar.step_s`.
pub fn power_curve(spec: &StudySpec, state: &DrivingState) -> Result<Vec<(f64, f64)>> {
    let (scene, grid) = super::evaluate::day_of_power(
        spec.solar.sun.model(),
        spec.solar.site,
        spec.solar.panel,
        state,
        spec.solar.start_tt_s,
        spec.solar.step_s,
    )?;
    Ok(rover_physics::solar::series::simulate(&scene, &grid)
        .iter()
        .map(|s| ((s.tt_s - spec.solar.start_tt_s) / 3600.0, s.power_w))
        .collect())
}
