//! The study file (TOML): every setting of `rover-mdo study`, with the seed's case as the
//! default of every key ([`DEFAULT_STUDY`], printed by `rover-mdo study --print-default`).
//!
//! Errors name the key and its line: the parser's own for unknown keys and wrong types,
//! [`IoError::Value`] for a value out of range.

use crate::error::{IoError, Result, read_text};
use rover_design::calibrate::TestPoint;
use rover_design::moo::Nsga2Params;
use rover_design::study::{
    ChoiceRule, ComparedRover, Constraint, DriveMassLaw, DriveModel, DriveTrain, DrivingState, Fidelity, Formulation,
    Gearmotor, Objective, Platform, SEED_HEADING_DEG, SEED_SLIP, SEED_SPEED_M_S, SEED_STATES_DEG, ScenarioSpec,
    SensParam, SensRange, SensitivitySettings, SolarSpec, StudySpec, SunModel, TestbedSpec, WheelDesign, WheelMass,
};
use rover_physics::error::Range;
use rover_physics::solar::{MeanMotion, Moon, Mount, Panel, Site, parse_utc};
use rover_physics::wheel::Grousers;
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The embedded default study: the seed's case, commented.
pub const DEFAULT_STUDY: &str = include_str!("default_study.toml");

/// The seed's measured testbed points (docs/model.md §6), the default calibration data.
pub const SEED_TESTBED_CSV: &str = include_str!("../../../../data/seed_testbed.csv");

macro_rules! file_struct {
    ($(#[$m:meta])* $name:ident { $($(#[$fm:meta])* $field:ident : $ty:ty = $def:expr),* $(,)? }) => {
        $(#[$m])*
        #[derive(Debug, Clone, PartialEq, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $name { $($(#[$fm])* pub $field: $ty),* }
        impl Default for $name {
            fn default() -> Self { Self { $($field: $def),* } }
        }
    };
}

file_struct!(
    /// `[platform]`.
    PlatformFile {
        /// Total mass \[kg\].
        mass_kg: f64 = 20.0,
        /// Gravity \[m s⁻²\].
        gravity_m_s2: f64 = 1.625,
        /// Wheelbase \[m\].
        wheelbase_m: f64 = 0.40,
        /// Track \[m\].
        track_m: f64 = 0.36,
        /// Centre-of-mass height above the ground \[m\].
        cg_height_m: f64 = 0.20,
        /// Centre of mass ahead of mid-wheelbase \[m\].
        cg_forward_m: f64 = 0.0,
        /// Motor efficiency \[-\].
        motor_efficiency: f64 = 0.75,
        /// Avionics power \[W\].
        avionics_w: f64 = 14.0,
        /// Whether braking returns power.
        regenerative_braking: bool = false,
    }
);

file_struct!(
    /// `[soil]`: a preset or a file.
    SoilRef {
        /// Preset name.
        preset: Option<String> = Some("kls1".into()),
        /// Soil file, relative to the study file.
        file: Option<PathBuf> = None,
    }
);

file_struct!(
    /// `[solar]`.
    SolarFile {
        /// Latitude \[deg\].
        latitude_deg: f64 = 44.12,
        /// Longitude \[deg\].
        longitude_deg: f64 = -19.51,
        /// `seed` or `ephemeris`.
        model: String = "seed".into(),
        /// Start of the mission (UTC, ISO 8601).
        start_utc: String = "2013-12-14T13:11:00Z".into(),
        /// Power sampling step \[h\].
        step_h: f64 = 1.0,
        /// Mission daylight \[days\].
        mission_daylight_days: f64 = 14.75,
        /// Panel area \[m²\].
        panel_area_m2: f64 = 0.1,
        /// Cell efficiency \[-\].
        panel_efficiency: f64 = 0.27,
        /// Mount.
        mount: String = "horizontal".into(),
    }
);

file_struct!(
    /// One `[[states]]` entry.
    StateFile {
        /// Name.
        name: String = String::new(),
        /// Longitudinal slope \[deg\], > 0 climbing.
        slope_deg: f64 = 0.0,
        /// Side slope \[deg\], > 0 right side down.
        side_slope_deg: f64 = 0.0,
        /// Heading from north, clockwise \[deg\].
        heading_deg: f64 = SEED_HEADING_DEG,
        /// Speed \[m/s\].
        speed_m_s: f64 = SEED_SPEED_M_S,
        /// Slip \[-\] (the `seed` formulation's).
        slip: f64 = SEED_SLIP,
        /// Towed load along the slope \[N\].
        towed_load_n: f64 = 0.0,
    }
);

file_struct!(
    /// `[study]`.
    StudyTable {
        /// `seed` or `operating-point`.
        formulation: String = "operating-point".into(),
    }
);

file_struct!(
    /// `[drive]`: the wheel drive of the `operating-point` formulation.
    DriveFile {
        /// `gearmotor` or `fixed` (the platform's motor_efficiency).
        model: String = "gearmotor".into(),
        /// Terminal resistance \[Ω\].
        resistance_ohm: f64 = 3.4,
        /// Torque constant \[N m/A\].
        torque_constant_nm_a: f64 = 0.0255,
        /// No-load current \[A\].
        no_load_current_a: f64 = 0.040,
        /// Gear ratio \[-\].
        gear_ratio: f64 = 231.0,
        /// Gearhead efficiency \[-\].
        gear_efficiency: f64 = 0.73,
        /// Continuous output torque rating \[N m\].
        rated_torque_nm: f64 = 2.0,
        /// Intermittent output torque limit \[N m\].
        max_torque_nm: f64 = 3.0,
    }
);

file_struct!(
    /// `[drive_mass]`: the mass of one drive from its peak torque.
    DriveMassFile {
        /// `linear` (base_kg, kg_per_nm) or `power` (coefficient_kg, exponent).
        law: String = "linear".into(),
        /// Linear law: mass at zero rating \[kg\].
        base_kg: Option<f64> = Some(0.15),
        /// Linear law: mass per N m of rating \[kg/(N m)\].
        kg_per_nm: Option<f64> = Some(0.035),
        /// Power law: mass of a 1 N m drive \[kg\].
        coefficient_kg: Option<f64> = None,
        /// Power law: exponent \[-\].
        exponent: Option<f64> = None,
        /// Rating over peak torque \[-\].
        sizing_factor: f64 = 2.0,
    }
);

file_struct!(
    /// `[design]`.
    DesignFile {
        /// Radius bounds \[m\].
        radius_m: [f64; 2] = [0.01, 0.15],
        /// Width bounds \[m\].
        width_m: [f64; 2] = [0.01, 0.20],
        /// Initial radius \[m\].
        initial_radius_m: f64 = 0.045,
        /// Initial width \[m\].
        initial_width_m: f64 = 0.06,
        /// Lug count.
        grousers: u32 = 0,
        /// Lug height \[m\].
        grouser_height_m: f64 = 0.0,
        /// Lug thickness \[m\].
        grouser_thickness_m: f64 = 0.0,
    }
);

file_struct!(
    /// `[objectives]`.
    ObjectivesFile {
        /// Objective names (none: the formulation's).
        list: Option<Vec<String>> = None,
    }
);

file_struct!(
    /// `[constraints]`.
    ConstraintsFile {
        /// b/(2r) band (`[]` for none).
        aspect_ratio: Vec<f64> = vec![0.438, 0.75],
        /// Smallest power margin in any state \[W\].
        min_power_margin_w: Option<f64> = None,
        /// Largest sinkage \[m\].
        max_sinkage_m: Option<f64> = None,
        /// Largest wheel mass \[kg\].
        max_wheel_mass_kg: Option<f64> = None,
        /// Largest wheel torque \[N m\].
        max_wheel_torque_nm: Option<f64> = None,
        /// Largest outer wheel diameter \[m\].
        stowage_diameter_m: Option<f64> = None,
    }
);

file_struct!(
    /// `[wheel_mass]`.
    WheelMassFile {
        /// Density \[kg m⁻³\].
        density_kg_m3: f64 = 2700.0,
        /// Wall thickness \[m\].
        thickness_m: f64 = 0.0015,
    }
);

file_struct!(
    /// `[choice]`.
    ChoiceFile {
        /// `max-traction`, `knee` or `closest-to-ideal` (none: the formulation's).
        rule: Option<String> = None,
        /// Front points left out at each end.
        exclude_extremes: usize = 1,
        /// Power-margin threshold \[W\].
        min_power_margin_w: Option<f64> = None,
    }
);

file_struct!(
    /// `[optimization]`.
    OptimizationFile {
        /// Fidelity.
        fidelity: String = "quasi-static".into(),
        /// Population.
        pop_size: usize = 50,
        /// Generations.
        n_gen: usize = 10,
        /// SBX probability per pair.
        sbx_prob: f64 = 0.9,
        /// SBX η.
        sbx_eta: f64 = 25.0,
        /// PM η.
        pm_eta: f64 = 25.0,
        /// PM probability per variable.
        pm_prob_var: f64 = 0.04,
        /// Rover time of a dynamic evaluation \[s\].
        dynamic_duration_s: f64 = 40.0,
        /// Time step of a dynamic evaluation \[s\].
        dynamic_dt_s: f64 = 0.05,
    }
);

file_struct!(
    /// `[sensitivity]`.
    SensitivityFile {
        /// Whether to run it.
        enabled: bool = true,
        /// Baseline lug count.
        baseline_grousers: u32 = 16,
        /// Baseline lug height \[m\].
        baseline_grouser_height_m: f64 = 0.003,
        /// Baseline lug thickness \[m\].
        baseline_grouser_thickness_m: f64 = 0.002,
        /// Radius range \[m\].
        radius_m: [f64; 2] = [0.0005, 0.5],
        /// Width range \[m\].
        width_m: [f64; 2] = [0.001, 1.0],
        /// Lug height range \[m\].
        lug_height_m: [f64; 2] = [0.001, 0.1],
        /// Lug width range \[m\].
        lug_width_m: [f64; 2] = [0.001, 0.1],
        /// Lug spacing range \[deg\].
        lug_spacing_deg: [f64; 2] = [2.0, 90.0],
        /// Points per sweep.
        sweep_points: usize = 21,
        /// Relative step of the local rates.
        relative_step: f64 = 0.05,
        /// Morris trajectories.
        morris_trajectories: usize = 20,
        /// Morris levels.
        morris_levels: usize = 4,
    }
);

file_struct!(
    /// One `[[scenarios.rovers]]` entry.
    RoverFile {
        /// Name.
        name: String = String::new(),
        /// Wheel radius \[m\] (none: the chosen design).
        radius_m: Option<f64> = None,
        /// Wheel width \[m\].
        width_m: Option<f64> = None,
        /// Mass \[kg\].
        mass_kg: f64 = 20.0,
        /// Remark for the report.
        note: String = String::new(),
    }
);

fn default_rovers() -> Vec<RoverFile> {
    let r = |name: &str, w: Option<(f64, f64)>, mass_kg: f64, note: &str| RoverFile {
        name: name.into(),
        radius_m: w.map(|w| w.0),
        width_m: w.map(|w| w.1),
        mass_kg,
        note: note.into(),
    };
    vec![
        r("initial", Some((0.045, 0.06)), 20.0, ""),
        r("chosen", None, 20.0, ""),
        r("rover-1", Some((0.09, 0.11)), 32.6, ""),
        r(
            "rover-2",
            Some((0.10, 0.08)),
            20.0,
            "assumption: the seed does not give rover-2's wheel",
        ),
    ]
}

file_struct!(
    /// `[scenarios]`.
    ScenariosFile {
        /// Whether to run them.
        enabled: bool = true,
        /// Scenario presets.
        list: Vec<String> = vec!["flat".into(), "climb-2.2".into(), "side-2.2".into()],
        /// Rover time per run \[s\].
        duration_s: f64 = 600.0,
        /// Time step \[s\].
        dt_s: f64 = 0.05,
        /// The rovers.
        rovers: Vec<RoverFile> = default_rovers(),
    }
);

file_struct!(
    /// `[testbed]`.
    TestbedFile {
        /// Whether to run it.
        enabled: bool = true,
        /// Slips of the sweeps.
        slips: Vec<f64> = vec![0.05, 0.1, 0.2, 0.33, 0.4, 0.5, 0.6, 0.74, 0.8],
        /// Calibrated parameters.
        calibrate: Vec<String> = vec!["K".into(), "n1".into()],
        /// Test data CSV, relative to the study file (default: the seed's points).
        data: Option<PathBuf> = None,
    }
);

fn default_states() -> Vec<StateFile> {
    SEED_STATES_DEG
        .iter()
        .map(|&(name, slope_deg, side_slope_deg)| StateFile {
            name: name.into(),
            slope_deg,
            side_slope_deg,
            ..StateFile::default()
        })
        .collect()
}

file_struct!(
    /// A whole study file.
    StudyFile {
        /// Report title.
        name: String = "Seed case: 20 kg lunar micro-rover at Chang'e-3 on KLS-1".into(),
        /// Output directory.
        out_dir: PathBuf = PathBuf::from("results"),
        /// Seed.
        seed: u64 = 1,
        /// Formulation.
        study: StudyTable = StudyTable::default(),
        /// Platform.
        platform: PlatformFile = PlatformFile::default(),
        /// Soil.
        soil: SoilRef = SoilRef::default(),
        /// Contact parameters.
        contact: crate::ContactFile = crate::ContactFile::default(),
        /// Solar.
        solar: SolarFile = SolarFile::default(),
        /// States.
        states: Vec<StateFile> = default_states(),
        /// Design variables.
        design: DesignFile = DesignFile::default(),
        /// Objectives.
        objectives: ObjectivesFile = ObjectivesFile::default(),
        /// Constraints.
        constraints: ConstraintsFile = ConstraintsFile::default(),
        /// Wheel mass model.
        wheel_mass: WheelMassFile = WheelMassFile::default(),
        /// Drive.
        drive: DriveFile = DriveFile::default(),
        /// Drive mass law.
        drive_mass: DriveMassFile = DriveMassFile::default(),
        /// Choice rule.
        choice: ChoiceFile = ChoiceFile::default(),
        /// Optimization.
        optimization: OptimizationFile = OptimizationFile::default(),
        /// Sensitivity.
        sensitivity: SensitivityFile = SensitivityFile::default(),
        /// Scenarios.
        scenarios: ScenariosFile = ScenariosFile::default(),
        /// Testbed.
        testbed: TestbedFile = TestbedFile::default(),
    }
);

/// A study read from a file: the validated spec and where it came from.
#[derive(Debug, Clone)]
pub struct LoadedStudy {
    /// The file as parsed.
    pub file: StudyFile,
    /// The validated spec.
    pub spec: StudySpec,
    /// The output directory.
    pub out_dir: PathBuf,
    /// The study file (`<embedded default>` for the default).
    pub source: PathBuf,
}

/// The 1-based line of `key` in `text`, within the table `table` (`""` for the top level,
/// `states` with `index` for the index-th `[[states]]`). `None` when the key is not written
/// (its default was used).
pub fn key_line(text: &str, table: &str, index: Option<usize>, key: &str) -> Option<usize> {
    let mut current = String::new();
    let mut counts: std::collections::HashMap<String, usize> = Default::default();
    let mut current_index = None;
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("").trim();
        if let Some(h) = line.strip_prefix("[[").and_then(|l| l.strip_suffix("]]")) {
            let h = h.trim().to_string();
            let c = counts.entry(h.clone()).or_insert(0);
            current_index = Some(*c);
            *c += 1;
            current = h;
            continue;
        }
        if let Some(h) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            current = h.trim().to_string();
            current_index = None;
            continue;
        }
        if current == table
            && (index.is_none() || index == current_index)
            && let Some((k, _)) = line.split_once('=')
            && k.trim() == key
        {
            return Some(i + 1);
        }
    }
    None
}

struct Ctx<'a> {
    text: &'a str,
    path: &'a Path,
}

impl Ctx<'_> {
    fn err(&self, table: &str, index: Option<usize>, key: &str, message: String) -> IoError {
        let full = match (table, index) {
            ("", _) => key.to_string(),
            (t, Some(i)) => format!("{t}[{i}].{key}"),
            (t, None) => format!("{t}.{key}"),
        };
        IoError::Value {
            path: self.path.to_path_buf(),
            line: key_line(self.text, table, index, key),
            key: full,
            message,
        }
    }

    fn num(&self, table: &str, index: Option<usize>, key: &str, v: f64, range: Range) -> Result<f64> {
        if range.contains(v) {
            Ok(v)
        } else {
            Err(self.err(
                table,
                index,
                key,
                format!(
                    "{} is out of range: valid range is {range}",
                    rover_physics::error::short_num(v)
                ),
            ))
        }
    }

    fn bounds(&self, table: &str, key: &str, b: [f64; 2], range: Range) -> Result<(f64, f64)> {
        self.num(table, None, key, b[0], range)?;
        self.num(table, None, key, b[1], range)?;
        if b[0] >= b[1] {
            return Err(self.err(
                table,
                None,
                key,
                format!("[{}, {}] must be [min, max] with min < max", b[0], b[1]),
            ));
        }
        Ok((b[0], b[1]))
    }

    fn physics<T>(&self, table: &str, key: &str, r: rover_physics::Result<T>) -> Result<T> {
        r.map_err(|e| self.err(table, None, key, e.to_string()))
    }
}

const POS: Range = Range::Open(0.0, f64::INFINITY);

impl StudyFile {
    /// Parse study TOML; `path` names the file in errors and resolves relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<StudyFile> {
        crate::error::parse_toml(text, path)
    }

    /// Validate into a spec. `text` is the file's text, for the line numbers of errors.
    pub fn resolve(&self, text: &str, path: &Path) -> Result<StudySpec> {
        let c = Ctx { text, path };
        let base = path.parent().unwrap_or(Path::new("."));
        let formulation = Formulation::parse("study.formulation", &self.study.formulation)
            .map_err(|e| c.err("study", None, "formulation", e.to_string()))?;
        let p = &self.platform;
        let t = "platform";
        let platform = Platform {
            mass_kg: c.num(t, None, "mass_kg", p.mass_kg, Range::Open(0.0, 1e5))?,
            gravity_m_s2: c.num(t, None, "gravity_m_s2", p.gravity_m_s2, Range::Open(0.0, 100.0))?,
            wheel_count: 4,
            wheelbase_m: c.num(t, None, "wheelbase_m", p.wheelbase_m, Range::Open(0.0, 20.0))?,
            track_m: c.num(t, None, "track_m", p.track_m, Range::Open(0.0, 20.0))?,
            cg_height_m: c.num(t, None, "cg_height_m", p.cg_height_m, Range::Open(0.0, 20.0))?,
            cg_forward_m: c.num(
                t,
                None,
                "cg_forward_m",
                p.cg_forward_m,
                Range::Open(-0.5 * p.wheelbase_m, 0.5 * p.wheelbase_m),
            )?,
            motor_efficiency: c.num(
                t,
                None,
                "motor_efficiency",
                p.motor_efficiency,
                Range::OpenClosed(0.0, 1.0),
            )?,
            avionics_w: c.num(t, None, "avionics_w", p.avionics_w, Range::ClosedOpen(0.0, 1e6))?,
            regenerative_braking: p.regenerative_braking,
        };
        // A calibrated model (a wheel file with [soil]) brings its fitted [contact] too;
        // the study's own [contact] keys win.
        let mut file_contact = None;
        let (soil_name, soil) = match (&self.soil.file, &self.soil.preset) {
            (Some(f), _) => {
                let full = base.join(f);
                let (soil, contact) = crate::soil_file::load_soil_with_contact(&full)?;
                file_contact = contact;
                (f.display().to_string(), soil)
            }
            (None, Some(name)) => {
                let soil = rover_physics::soil::preset(name).ok_or_else(|| {
                    c.err(
                        "soil",
                        None,
                        "preset",
                        format!(
                            "unknown preset {name:?}; valid: {}",
                            rover_physics::soil::PRESET_NAMES.join(", ")
                        ),
                    )
                })?;
                (name.clone(), soil)
            }
            (None, None) => return Err(c.err("soil", None, "preset", "give a preset or a file".into())),
        };
        let contact = match &file_contact {
            Some(fc) => self.contact.or(fc).resolve(),
            None => self.contact.resolve(),
        };

        let s = &self.solar;
        let t = "solar";
        let lat = c.num(t, None, "latitude_deg", s.latitude_deg, Range::Closed(-90.0, 90.0))?;
        let lon = c.num(t, None, "longitude_deg", s.longitude_deg, Range::Closed(-360.0, 360.0))?;
        let site = c.physics(t, "latitude_deg", Site::from_degrees(lat, lon))?;
        let start_tt_s = c
            .physics(t, "start_utc", parse_utc("solar.start_utc", &s.start_utc))?
            .to_tt_seconds();
        let sun = match s.model.as_str() {
            "seed" => SunModel::Seed(c.physics(t, "model", MeanMotion::seed_moon(0.0))?),
            "ephemeris" => SunModel::Ephemeris(Moon::default()),
            other => {
                return Err(c.err(
                    t,
                    None,
                    "model",
                    format!("unknown model {other:?}; valid: seed, ephemeris"),
                ));
            }
        };
        let mount = c.physics(t, "mount", Mount::parse(&s.mount))?;
        let panel = Panel::new(
            c.num(t, None, "panel_area_m2", s.panel_area_m2, Range::Open(0.0, 1e3))?,
            c.num(
                t,
                None,
                "panel_efficiency",
                s.panel_efficiency,
                Range::OpenClosed(0.0, 1.0),
            )?,
            mount,
        )
        .map_err(|e| c.err(t, None, "panel_area_m2", e.to_string()))?;
        let solar = SolarSpec {
            site,
            sun,
            start_tt_s: if matches!(sun, SunModel::Seed(_)) {
                0.0
            } else {
                start_tt_s
            },
            step_s: c.num(t, None, "step_h", s.step_h, Range::OpenClosed(0.0, 24.0))? * 3600.0,
            mission_daylight_s: c.num(
                t,
                None,
                "mission_daylight_days",
                s.mission_daylight_days,
                Range::OpenClosed(0.0, 366.0),
            )? * 86_400.0,
            panel,
        };

        if self.states.is_empty() {
            return Err(c.err("", None, "states", "give at least one [[states]] entry".into()));
        }
        let mut states = Vec::new();
        for (i, st) in self.states.iter().enumerate() {
            let t = "states";
            let ix = Some(i);
            if st.name.trim().is_empty() {
                return Err(c.err(t, ix, "name", "every state needs a name".into()));
            }
            let slope = Range::Open(-45.0, 45.0);
            states.push(DrivingState {
                name: st.name.clone(),
                slope_rad: c.num(t, ix, "slope_deg", st.slope_deg, slope)?.to_radians(),
                side_slope_rad: c.num(t, ix, "side_slope_deg", st.side_slope_deg, slope)?.to_radians(),
                heading_rad: c
                    .num(t, ix, "heading_deg", st.heading_deg, Range::Closed(-360.0, 360.0))?
                    .to_radians(),
                speed_m_s: c.num(t, ix, "speed_m_s", st.speed_m_s, Range::OpenClosed(0.0, 2.0))?,
                slip: c.num(t, ix, "slip", st.slip, Range::Closed(0.0, 0.9))?,
                towed_load_n: c.num(t, ix, "towed_load_n", st.towed_load_n, Range::ClosedOpen(0.0, 1e6))?,
            });
        }

        let d = &self.design;
        let t = "design";
        let radius_bounds_m = c.bounds(t, "radius_m", d.radius_m, Range::Open(0.0, 5.0))?;
        let width_bounds_m = c.bounds(t, "width_m", d.width_m, Range::Open(0.0, 5.0))?;
        let grousers = Grousers {
            count: d.grousers,
            height_m: c.num(t, None, "grouser_height_m", d.grouser_height_m, Range::Closed(0.0, 1.0))?,
            thickness_m: c.num(
                t,
                None,
                "grouser_thickness_m",
                d.grouser_thickness_m,
                Range::Closed(0.0, 1.0),
            )?,
        };
        let initial = WheelDesign {
            radius_m: c.num(t, None, "initial_radius_m", d.initial_radius_m, POS)?,
            width_m: c.num(t, None, "initial_width_m", d.initial_width_m, POS)?,
            grousers,
        };
        c.physics(t, "initial_radius_m", initial.geometry())?;

        let objectives = match &self.objectives.list {
            None => formulation.default_objectives(),
            Some(list) => list
                .iter()
                .map(|o| {
                    Objective::parse("objectives.list", o).map_err(|e| c.err("objectives", None, "list", e.to_string()))
                })
                .collect::<Result<Vec<_>>>()?,
        };
        if !(1..=3).contains(&objectives.len()) {
            return Err(c.err(
                "objectives",
                None,
                "list",
                format!(
                    "{} objectives: give one to three of {}",
                    objectives.len(),
                    Objective::ALL.map(|o| o.name()).join(", ")
                ),
            ));
        }

        let dr = &self.drive;
        let t = "drive";
        let drive_model = match dr.model.as_str() {
            "gearmotor" => DriveModel::Gearmotor(Gearmotor {
                resistance_ohm: c.num(
                    t,
                    None,
                    "resistance_ohm",
                    dr.resistance_ohm,
                    Range::ClosedOpen(0.0, 1e4),
                )?,
                torque_constant_nm_a: c.num(
                    t,
                    None,
                    "torque_constant_nm_a",
                    dr.torque_constant_nm_a,
                    Range::Open(0.0, 100.0),
                )?,
                no_load_current_a: c.num(
                    t,
                    None,
                    "no_load_current_a",
                    dr.no_load_current_a,
                    Range::ClosedOpen(0.0, 100.0),
                )?,
                gear_ratio: c.num(t, None, "gear_ratio", dr.gear_ratio, Range::Closed(1.0, 1e5))?,
                gear_efficiency: c.num(
                    t,
                    None,
                    "gear_efficiency",
                    dr.gear_efficiency,
                    Range::OpenClosed(0.0, 1.0),
                )?,
                rated_torque_nm: c.num(t, None, "rated_torque_nm", dr.rated_torque_nm, Range::Open(0.0, 1e5))?,
                max_torque_nm: c.num(
                    t,
                    None,
                    "max_torque_nm",
                    dr.max_torque_nm,
                    Range::Closed(dr.rated_torque_nm, 1e5),
                )?,
            }),
            "fixed" => DriveModel::Fixed {
                efficiency: platform.motor_efficiency,
            },
            other => {
                return Err(c.err(
                    t,
                    None,
                    "model",
                    format!("unknown drive model {other:?}; valid: gearmotor, fixed"),
                ));
            }
        };
        let dm = &self.drive_mass;
        let t = "drive_mass";
        let sizing_factor = c.num(t, None, "sizing_factor", dm.sizing_factor, Range::Closed(1.0, 100.0))?;
        let need = |v: Option<f64>, key: &str, law: &str, keys: &str, range: Range| -> Result<f64> {
            match v {
                Some(x) => c.num(t, None, key, x, range),
                None => Err(c.err(
                    t,
                    None,
                    "law",
                    format!("law {law:?} needs its parameters {keys}; {key} is missing"),
                )),
            }
        };
        let drive_mass = match dm.law.as_str() {
            "linear" => DriveMassLaw::Linear {
                base_kg: need(
                    dm.base_kg,
                    "base_kg",
                    "linear",
                    "base_kg, kg_per_nm",
                    Range::ClosedOpen(0.0, 1e4),
                )?,
                kg_per_nm: need(
                    dm.kg_per_nm,
                    "kg_per_nm",
                    "linear",
                    "base_kg, kg_per_nm",
                    Range::ClosedOpen(0.0, 1e4),
                )?,
                sizing_factor,
            },
            "power" => DriveMassLaw::Power {
                coefficient_kg: need(
                    dm.coefficient_kg,
                    "coefficient_kg",
                    "power",
                    "coefficient_kg, exponent",
                    Range::Open(0.0, 1e4),
                )?,
                exponent: need(
                    dm.exponent,
                    "exponent",
                    "power",
                    "coefficient_kg, exponent",
                    Range::Closed(0.0, 3.0),
                )?,
                sizing_factor,
            },
            other => {
                return Err(c.err(
                    t,
                    None,
                    "law",
                    format!("unknown mass law {other:?}; valid: linear (base_kg, kg_per_nm), power (coefficient_kg, exponent)"),
                ));
            }
        };
        let drive = DriveTrain {
            model: drive_model,
            mass: drive_mass,
        };
        drive
            .validate()
            .map_err(|e| c.err("drive_mass", None, "law", e.to_string()))?;

        let k = &self.constraints;
        let t = "constraints";
        let mut constraints = Vec::new();
        match k.aspect_ratio.as_slice() {
            [] => {}
            [lo, hi] => {
                let (min, max) = c.bounds(t, "aspect_ratio", [*lo, *hi], POS)?;
                constraints.push(Constraint::AspectRatio { min, max });
            }
            other => {
                return Err(c.err(
                    t,
                    None,
                    "aspect_ratio",
                    format!("{other:?}: give [min, max] or [] for none"),
                ));
            }
        }
        if let Some(v) = k.min_power_margin_w.or(if formulation == Formulation::OperatingPoint {
            Some(0.0)
        } else {
            None
        }) {
            constraints.push(Constraint::MinPowerMargin {
                min_w: c.num(t, None, "min_power_margin_w", v, Range::Open(-1e6, 1e6))?,
            });
        }
        if let Some(v) = k.max_sinkage_m {
            constraints.push(Constraint::MaxSinkage {
                max_m: c.num(t, None, "max_sinkage_m", v, Range::Open(0.0, 1.0))?,
            });
        }
        if let Some(v) = k.max_wheel_mass_kg {
            constraints.push(Constraint::MaxWheelMass {
                max_kg: c.num(t, None, "max_wheel_mass_kg", v, Range::Open(0.0, 1e4))?,
            });
        }
        // The operating-point formulation's defaults: every state's margin non-negative, the
        // wheel torque within the drive's continuous rating, the wheel within a 0.30 m
        // stowage diameter (the seed's 0.15 m radius bound, lugs included).
        let op = formulation == Formulation::OperatingPoint;
        let rated = match drive.model {
            DriveModel::Gearmotor(g) => Some(g.rated_torque_nm),
            DriveModel::Fixed { .. } => None,
        };
        if let Some(v) = k.max_wheel_torque_nm.or(if op { rated } else { None }) {
            constraints.push(Constraint::MaxWheelTorque {
                max_nm: c.num(t, None, "max_wheel_torque_nm", v, Range::Open(0.0, 1e5))?,
            });
        }
        if let Some(v) = k.stowage_diameter_m.or(if op { Some(0.30) } else { None }) {
            constraints.push(Constraint::StowageDiameter {
                max_m: c.num(t, None, "stowage_diameter_m", v, Range::Open(0.0, 20.0))?,
            });
        }
        let wheel_mass = WheelMass {
            density_kg_m3: c.num(
                "wheel_mass",
                None,
                "density_kg_m3",
                self.wheel_mass.density_kg_m3,
                Range::Open(0.0, 3e4),
            )?,
            thickness_m: c.num(
                "wheel_mass",
                None,
                "thickness_m",
                self.wheel_mass.thickness_m,
                Range::Open(0.0, 0.1),
            )?,
        };
        let ch = &self.choice;
        let rule = ch.rule.clone().unwrap_or_else(|| {
            match formulation {
                Formulation::Seed => "max-traction",
                Formulation::OperatingPoint => "closest-to-ideal",
            }
            .into()
        });
        let choice = match rule.as_str() {
            "max-traction" => ChoiceRule::MaxTraction {
                exclude_extremes: ch.exclude_extremes,
                min_power_margin_w: ch
                    .min_power_margin_w
                    .map(|v| c.num("choice", None, "min_power_margin_w", v, Range::Open(-1e6, 1e6)))
                    .transpose()?,
            },
            "knee" => ChoiceRule::Knee,
            "closest-to-ideal" => ChoiceRule::ClosestToIdeal,
            other => {
                return Err(c.err(
                    "choice",
                    None,
                    "rule",
                    format!("unknown rule {other:?}; valid: max-traction, knee, closest-to-ideal"),
                ));
            }
        };

        let o = &self.optimization;
        let t = "optimization";
        let fidelity = Fidelity::parse("optimization.fidelity", &o.fidelity)
            .map_err(|e| c.err(t, None, "fidelity", e.to_string()))?;
        use rover_physics::limits::{MAX_GENERATIONS, MAX_MORRIS_LEVELS, MAX_POP_SIZE, MAX_SWEEP_POINTS};
        if o.pop_size < 4 || o.pop_size % 2 != 0 || o.pop_size > MAX_POP_SIZE {
            return Err(c.err(
                t,
                None,
                "pop_size",
                format!(
                    "{} is out of range: valid is an even number in [4, {MAX_POP_SIZE}]",
                    o.pop_size
                ),
            ));
        }
        if o.n_gen < 1 || o.n_gen > MAX_GENERATIONS {
            return Err(c.err(
                t,
                None,
                "n_gen",
                format!("{} is out of range: valid range is [1, {MAX_GENERATIONS}]", o.n_gen),
            ));
        }
        let nsga2 = Nsga2Params {
            pop_size: o.pop_size,
            n_gen: o.n_gen,
            sbx_prob: c.num(t, None, "sbx_prob", o.sbx_prob, Range::Closed(0.0, 1.0))?,
            sbx_eta: c.num(t, None, "sbx_eta", o.sbx_eta, Range::ClosedOpen(0.0, 1e4))?,
            pm_eta: c.num(t, None, "pm_eta", o.pm_eta, Range::ClosedOpen(0.0, 1e4))?,
            pm_prob_var: Some(c.num(t, None, "pm_prob_var", o.pm_prob_var, Range::Closed(0.0, 1.0))?),
            ..Nsga2Params::default()
        };
        let dynamic_duration_s = c.num(
            t,
            None,
            "dynamic_duration_s",
            o.dynamic_duration_s,
            Range::OpenClosed(1.0, 3600.0),
        )?;
        let dynamic_dt_s = c.num(t, None, "dynamic_dt_s", o.dynamic_dt_s, Range::OpenClosed(0.0, 0.2))?;

        let se = &self.sensitivity;
        let t = "sensitivity";
        let sensitivity = if se.enabled {
            let range = |param: SensParam, key: &str, b: [f64; 2], scale: f64| -> Result<SensRange> {
                let (lo, hi) = c.bounds(t, key, b, POS)?;
                Ok(SensRange {
                    param,
                    lo: lo * scale,
                    hi: hi * scale,
                })
            };
            if se.morris_trajectories > 0
                && (se.morris_levels < 2 || se.morris_levels % 2 != 0 || se.morris_levels > MAX_MORRIS_LEVELS)
            {
                return Err(c.err(
                    t,
                    None,
                    "morris_levels",
                    format!(
                        "{} is out of range: valid is an even number in [2, {MAX_MORRIS_LEVELS}]",
                        se.morris_levels
                    ),
                ));
            }
            if se.sweep_points < 2 || se.sweep_points > MAX_SWEEP_POINTS {
                return Err(c.err(
                    t,
                    None,
                    "sweep_points",
                    format!(
                        "{} is out of range: valid range is [2, {MAX_SWEEP_POINTS}]",
                        se.sweep_points
                    ),
                ));
            }
            if se.morris_trajectories > MAX_SWEEP_POINTS {
                return Err(c.err(
                    t,
                    None,
                    "morris_trajectories",
                    format!(
                        "{} is out of range: valid range is [0, {MAX_SWEEP_POINTS}]",
                        se.morris_trajectories
                    ),
                ));
            }
            Some(SensitivitySettings {
                baseline: WheelDesign {
                    radius_m: initial.radius_m,
                    width_m: initial.width_m,
                    grousers: Grousers {
                        count: se.baseline_grousers,
                        height_m: c.num(
                            t,
                            None,
                            "baseline_grouser_height_m",
                            se.baseline_grouser_height_m,
                            Range::Closed(0.0, 1.0),
                        )?,
                        thickness_m: c.num(
                            t,
                            None,
                            "baseline_grouser_thickness_m",
                            se.baseline_grouser_thickness_m,
                            Range::Closed(0.0, 1.0),
                        )?,
                    },
                },
                ranges: vec![
                    range(SensParam::Radius, "radius_m", se.radius_m, 1.0)?,
                    range(SensParam::Width, "width_m", se.width_m, 1.0)?,
                    range(SensParam::LugHeight, "lug_height_m", se.lug_height_m, 1.0)?,
                    range(SensParam::LugWidth, "lug_width_m", se.lug_width_m, 1.0)?,
                    range(
                        SensParam::LugSpacing,
                        "lug_spacing_deg",
                        se.lug_spacing_deg,
                        1f64.to_radians(),
                    )?,
                ],
                sweep_points: se.sweep_points,
                relative_step: c.num(t, None, "relative_step", se.relative_step, Range::Open(0.0, 0.5))?,
                morris_trajectories: se.morris_trajectories,
                morris_levels: se.morris_levels,
                seed: self.seed,
            })
        } else {
            None
        };

        let sc = &self.scenarios;
        let t = "scenarios";
        for name in &sc.list {
            if !rover_physics::sim::SCENARIO_PRESETS.contains(&name.as_str()) {
                return Err(c.err(
                    t,
                    None,
                    "list",
                    format!(
                        "unknown scenario {name:?}; valid: {}",
                        rover_physics::sim::SCENARIO_PRESETS.join(", ")
                    ),
                ));
            }
        }
        let mut rovers = Vec::new();
        for (i, r) in sc.rovers.iter().enumerate() {
            let t = "scenarios.rovers";
            let ix = Some(i);
            let wheel = match (r.radius_m, r.width_m) {
                (Some(rr), Some(bb)) => Some(WheelDesign {
                    radius_m: c.num(t, ix, "radius_m", rr, Range::Open(0.0, 5.0))?,
                    width_m: c.num(t, ix, "width_m", bb, Range::Open(0.0, 5.0))?,
                    grousers,
                }),
                (None, None) => None,
                _ => {
                    return Err(c.err(
                        t,
                        ix,
                        "radius_m",
                        "give both radius_m and width_m, or neither (the chosen design)".into(),
                    ));
                }
            };
            rovers.push(ComparedRover {
                name: r.name.clone(),
                wheel,
                mass_kg: c.num(t, ix, "mass_kg", r.mass_kg, Range::Open(0.0, 1e5))?,
                note: r.note.clone(),
            });
        }
        let scenarios = ScenarioSpec {
            enabled: sc.enabled,
            scenarios: sc.list.clone(),
            rovers,
            duration_s: c.num(t, None, "duration_s", sc.duration_s, Range::OpenClosed(1.0, 1e5))?,
            dt_s: c.num(t, None, "dt_s", sc.dt_s, Range::OpenClosed(0.0, 0.2))?,
        };

        let tb = &self.testbed;
        let t = "testbed";
        for s in &tb.slips {
            c.num(t, None, "slips", *s, Range::Closed(-0.9, 0.95))?;
        }
        if tb.enabled {
            let mut distinct = tb.slips.clone();
            distinct.sort_by(f64::total_cmp);
            distinct.dedup();
            if distinct.len() < 2 {
                return Err(c.err(
                    t,
                    None,
                    "slips",
                    format!(
                        "{} distinct slips given; the testbed sweep and its plot need at least 2 \
                         (or set enabled = false)",
                        distinct.len()
                    ),
                ));
            }
        }
        for p in &tb.calibrate {
            rover_design::calibrate::CalibParam::parse(p).map_err(|e| c.err(t, None, "calibrate", e.to_string()))?;
        }
        let (data, data_source): (Vec<TestPoint>, String) = match &tb.data {
            Some(f) => {
                let full = base.join(f);
                (
                    crate::calibration_data::parse_test_points(&read_text(&full)?, &full)?,
                    f.display().to_string(),
                )
            }
            None => (
                crate::calibration_data::parse_test_points(SEED_TESTBED_CSV, Path::new("data/seed_testbed.csv"))?,
                "data/seed_testbed.csv (the seed's measured points, docs/model.md §6)".into(),
            ),
        };
        let testbed = TestbedSpec {
            enabled: tb.enabled,
            slips: tb.slips.clone(),
            calibrate: tb.calibrate.clone(),
            data,
            data_source,
        };

        let spec = StudySpec {
            name: self.name.clone(),
            formulation,
            drive,
            platform,
            soil_name,
            soil,
            contact,
            solar,
            states,
            optimization_fidelity: fidelity,
            dynamic_duration_s,
            dynamic_dt_s,
            initial,
            radius_bounds_m,
            width_bounds_m,
            objectives,
            constraints,
            wheel_mass,
            choice,
            nsga2,
            seed: self.seed,
            sensitivity,
            scenarios,
            testbed,
        };
        spec.validate().map_err(|e| IoError::Value {
            path: path.to_path_buf(),
            line: None,
            key: "study".into(),
            message: e.to_string(),
        })?;
        Ok(spec)
    }
}

/// Read, parse and validate a study file.
pub fn load_study(path: &Path) -> Result<LoadedStudy> {
    let text = read_text(path)?;
    study_from_text(&text, path)
}

/// Read a study file, or the embedded default when `path` is `None`, with the formulation
/// replaced when given ([`study_from_text_as`]).
pub fn load_study_as(path: Option<&Path>, formulation: Option<&str>) -> Result<LoadedStudy> {
    match path {
        Some(p) => study_from_text_as(&read_text(p)?, p, formulation),
        None => study_from_text_as(DEFAULT_STUDY, Path::new("<embedded default study>"), formulation),
    }
}

/// The embedded default study.
pub fn default_study() -> Result<LoadedStudy> {
    study_from_text(DEFAULT_STUDY, Path::new("<embedded default study>"))
}

/// Parse and validate study text; `path` names it in errors and resolves relative paths.
pub fn study_from_text(text: &str, path: &Path) -> Result<LoadedStudy> {
    study_from_text_as(text, path, None)
}

/// [`study_from_text`] with the formulation replaced by `formulation` (`seed`,
/// `operating-point`) when given, as `rover-mdo study --formulation` does; the defaults that
/// depend on it (objectives, constraints, choice rule) follow it.
pub fn study_from_text_as(text: &str, path: &Path, formulation: Option<&str>) -> Result<LoadedStudy> {
    let mut file = StudyFile::parse(text, path)?;
    if let Some(f) = formulation {
        file.study.formulation = f.to_string();
    }
    let spec = file.resolve(text, path)?;
    Ok(LoadedStudy {
        out_dir: file.out_dir.clone(),
        file,
        spec,
        source: path.to_path_buf(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_default_is_the_default_of_every_key() {
        let parsed = StudyFile::parse(DEFAULT_STUDY, Path::new("default")).unwrap();
        assert_eq!(parsed, StudyFile::default());
        let empty = StudyFile::parse("", Path::new("empty")).unwrap();
        assert_eq!(empty, StudyFile::default());
        default_study().unwrap();
    }

    #[test]
    fn an_unknown_key_is_named_with_its_line() {
        let text = "name = \"x\"\n\n[platform]\nmass_kg = 20.0\nmass_lb = 44.0\n";
        let e = study_from_text(text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("mass_lb") && e.contains("line 5"), "{e}");
    }

    #[test]
    fn a_wrong_type_is_named_with_its_line() {
        let text = "[optimization]\npop_size = \"fifty\"\n";
        let e = study_from_text(text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("pop_size") && e.contains("line 2"), "{e}");
    }

    #[test]
    fn an_out_of_range_value_is_named_with_its_key_line_and_range() {
        let text = "[platform]\nmass_kg = 20.0\nmotor_efficiency = 1.5\n";
        let e = study_from_text(text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(
            e.contains("platform.motor_efficiency")
                && e.contains("line 3")
                && e.contains("1.5")
                && e.contains("(0, 1]"),
            "{e}"
        );
        let text = "[[states]]\nname = \"a\"\n[[states]]\nname = \"b\"\nslope_deg = 60.0\n";
        let e = study_from_text(text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("states[1].slope_deg") && e.contains("line 5"), "{e}");
        let text = "[design]\nradius_m = [0.2, 0.1]\n";
        let e = study_from_text(text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("design.radius_m") && e.contains("line 2"), "{e}");
        let text = "[optimization]\npop_size = 7\n";
        let e = study_from_text(text, Path::new("s.toml")).unwrap_err().to_string();
        assert!(e.contains("optimization.pop_size") && e.contains("line 2"), "{e}");
    }

    #[test]
    fn the_formulation_sets_the_default_objectives_constraints_and_rule() {
        let op = default_study().unwrap().spec;
        assert_eq!(op.formulation, Formulation::OperatingPoint);
        assert_eq!(
            op.objectives,
            vec![Objective::Capability, Objective::PowerMargin, Objective::MobilityMass]
        );
        assert_eq!(op.choice, ChoiceRule::ClosestToIdeal);
        assert!(op.constraints.contains(&Constraint::MaxWheelTorque { max_nm: 2.0 }));
        assert!(op.constraints.contains(&Constraint::StowageDiameter { max_m: 0.30 }));
        assert!(op.constraints.contains(&Constraint::MinPowerMargin { min_w: 0.0 }));
        assert_eq!(op.platform.avionics_w, 14.0);
        let seed = study_from_text_as(DEFAULT_STUDY, Path::new("d"), Some("seed"))
            .unwrap()
            .spec;
        assert_eq!(seed.formulation, Formulation::Seed);
        assert_eq!(
            seed.objectives,
            vec![Objective::TractiveCoefficient, Objective::PowerMargin]
        );
        assert_eq!(
            seed.constraints,
            vec![Constraint::AspectRatio { min: 0.438, max: 0.75 }]
        );
        assert!(matches!(
            seed.choice,
            ChoiceRule::MaxTraction {
                exclude_extremes: 1,
                ..
            }
        ));
        // A file's own list wins over the formulation's.
        let text = "[objectives]\nlist = [\"capability\", \"mobility_mass_kg\"]\n";
        let s = study_from_text(text, Path::new("s.toml")).unwrap().spec;
        assert_eq!(s.objectives, vec![Objective::Capability, Objective::MobilityMass]);
        let e = study_from_text("[objectives]\nlist = []\n", Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("objectives.list") && e.contains("line 2"), "{e}");
    }

    #[test]
    fn key_line_tracks_tables_and_arrays_of_tables() {
        let text = "a = 1\n[t]\nk = 2 # c\n[[s]]\nk = 3\n[[s]]\nk = 4\n";
        assert_eq!(key_line(text, "", None, "a"), Some(1));
        assert_eq!(key_line(text, "t", None, "k"), Some(3));
        assert_eq!(key_line(text, "s", Some(1), "k"), Some(7));
        assert_eq!(key_line(text, "t", None, "missing"), None);
    }
}
