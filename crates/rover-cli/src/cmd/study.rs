//! `rover-mdo study`, `rover-mdo sensitivity` and `rover-mdo optimize`: the design study of
//! seed §4–§5 from a study file (or the embedded default), with progress per stage.

use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rover_design::moo::RunStamp;
use rover_design::moo::{Control, Nsga2, Nsga2State};
use rover_design::study::{
    DesignEvaluator, Fidelity, Formulation, Optimization, StudySpec, WheelProblem, power_curve, run_scenarios,
    summarize, verify_testbed,
};
use rover_io::moo_files::{read_checkpoint_file, write_checkpoint, write_stamped_checkpoint};
use rover_io::study::fingerprint;
use rover_io::study::report::{FormulationRun, SEED_POINTS, SeedWheel};
use rover_io::study::{DEFAULT_STUDY, LoadedStudy, StudyOutputs, load_study_as, write_outputs};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Flags shared by the study commands.
#[derive(Debug, Args, Clone)]
pub struct StudyArgs {
    /// Study file (TOML); the embedded default (the seed's case) when left out.
    pub file: Option<PathBuf>,
    /// Output directory (overrides the file's `out_dir`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A fast smoke run: smaller population and fewer generations, coarser sensitivity,
    /// 60 s scenarios.
    #[arg(long)]
    pub quick: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Continue an interrupted optimization from `OUT/checkpoint.json`.
    #[arg(long)]
    pub resume: bool,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// The formulation of the objectives, replacing the file's `[study] formulation`.
    #[arg(long, value_parser = ["seed", "operating-point"])]
    pub formulation: Option<String>,
    /// Skip the other formulation's optimization and the seed's wheels under both.
    #[arg(long)]
    pub no_compare: bool,
    /// Remove the outputs another command left in the output directory (those its
    /// `manifest.json` lists) instead of refusing it: `sensitivity` and `optimize` refuse a
    /// directory holding another command's outputs, which they would not rewrite.
    #[arg(long)]
    pub replace: bool,
}

/// `rover-mdo study`.
#[derive(Debug, Args)]
pub struct StudyCmd {
    #[command(flatten)]
    pub args: StudyArgs,
    /// Print the embedded default study file, commented, and exit.
    #[arg(long)]
    pub print_default: bool,
}

/// Which stages to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stages {
    /// Everything.
    All,
    /// The sensitivity analysis.
    Sensitivity,
    /// The optimization.
    Optimize,
}

impl Stages {
    /// The command these stages are, as the output directory's manifest records it.
    pub fn command(self) -> rover_io::study::StudyCommand {
        match self {
            Stages::All => rover_io::study::StudyCommand::Study,
            Stages::Sensitivity => rover_io::study::StudyCommand::Sensitivity,
            Stages::Optimize => rover_io::study::StudyCommand::Optimize,
        }
    }
}

fn load(a: &StudyArgs) -> Result<LoadedStudy> {
    let mut s = load_study_as(a.file.as_deref(), a.formulation.as_deref())?;
    if a.quick {
        quicken(&mut s.spec);
    }
    if let Some(o) = &a.out {
        s.out_dir = o.clone();
    }
    Ok(s)
}

/// The `--quick` reductions: population 16 × 4 generations, 5-point sweeps with 4 Morris
/// trajectories, 60 s scenarios and 10 s dynamic evaluations.
pub fn quicken(spec: &mut StudySpec) {
    spec.nsga2.pop_size = spec.nsga2.pop_size.min(16);
    spec.nsga2.n_gen = spec.nsga2.n_gen.min(4);
    if let Some(se) = &mut spec.sensitivity {
        se.sweep_points = se.sweep_points.min(5);
        se.morris_trajectories = se.morris_trajectories.min(4);
    }
    spec.scenarios.duration_s = spec.scenarios.duration_s.min(60.0);
    spec.dynamic_duration_s = spec.dynamic_duration_s.min(10.0);
}

fn spinner(quiet: bool, msg: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::new_spinner();
    b.set_style(
        ProgressStyle::with_template("{spinner} {msg} {elapsed}").unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    b.set_message(msg.to_string());
    b.enable_steady_tick(std::time::Duration::from_millis(200));
    b
}

/// Run the optimization stage, checkpointing every generation into `checkpoint` (stamped
/// with `stamp`, the run's identity) and, with `resume`, continuing from it when it is of
/// the same study.
pub fn optimize(
    spec: &StudySpec,
    evaluator: &DesignEvaluator,
    checkpoint: Option<&Path>,
    stamp: Option<&RunStamp>,
    resume: bool,
    quiet: bool,
) -> Result<Optimization> {
    let problem = WheelProblem::new(spec, evaluator);
    let algo = Nsga2::new(spec.nsga2.clone()).context("optimization settings")?;
    let bar = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(spec.nsga2.n_gen as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("optimization {bar:30} {pos}/{len} generations {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut failure = None;
    let mut observer = |s: &Nsga2State| {
        let feasible = s.population.iter().filter(|m| m.is_feasible()).count();
        bar.set_position(s.generation as u64);
        bar.set_message(format!("front {}, feasible {feasible}", s.front().len()));
        tracing::info!(generation = s.generation, feasible, "generation done");
        let written = match (checkpoint, stamp) {
            (Some(cp), Some(st)) => write_stamped_checkpoint(cp, s, st),
            (Some(cp), None) => write_checkpoint(cp, s),
            (None, _) => Ok(()),
        };
        if let Err(e) = written {
            failure = Some(anyhow::Error::new(e).context("checkpoint"));
            return Control::Stop;
        }
        Control::Continue
    };
    let start = match (resume, checkpoint) {
        (true, Some(cp)) if cp.exists() => {
            let file = read_checkpoint_file(cp).context("--resume")?;
            if let Some(new) = stamp {
                match &file.run {
                    None => bail!(
                        "--resume: {} carries no study fingerprint (it is not a study's checkpoint, or an older one); run without --resume",
                        cp.display()
                    ),
                    Some(old) => {
                        if let Some(why) = fingerprint::difference(old, new) {
                            bail!(
                                "--resume: {} is of another study (run {}): {why}",
                                cp.display(),
                                rover_io::error::sanitize(&old.run_id, 40)
                            );
                        }
                    }
                }
            }
            let st = file.state;
            if st.seed != spec.seed || !st.params.same_operators(&spec.nsga2) || st.problem != "wheel-design" {
                bail!(
                    "--resume: {} is from another study (seed, operators or problem differ)",
                    cp.display()
                );
            }
            Some(st)
        }
        (true, Some(cp)) => {
            tracing::warn!(checkpoint = %cp.display(), "--resume: no checkpoint yet; starting the optimization from scratch");
            None
        }
        _ => None,
    };
    let state = match start {
        Some(s) => algo.resume(&problem, s, &mut observer)?,
        None => algo.run(&problem, spec.seed, &mut observer)?,
    };
    bar.finish_and_clear();
    if let Some(e) = failure {
        return Err(e);
    }
    Ok(summarize(spec, &problem, state)?)
}

/// The study under its other formulation (quasi-static, without checkpoints) and the seed's
/// two reported wheels evaluated under both formulations.
fn compare_formulations(
    a: &StudyArgs,
    spec: &StudySpec,
    qs: &DesignEvaluator,
) -> Result<(Option<FormulationRun>, Vec<SeedWheel>)> {
    let other_name = match spec.formulation {
        Formulation::Seed => "operating-point",
        Formulation::OperatingPoint => "seed",
    };
    let mut other = load_study_as(a.file.as_deref(), Some(other_name))?;
    if a.quick {
        quicken(&mut other.spec);
    }
    let ospec = other.spec;
    let oev = DesignEvaluator::new(&ospec, Fidelity::QuasiStatic)?;
    let optimization = optimize(&ospec, &oev, None, None, false, true)?;
    let seed_wheels = SEED_POINTS
        .iter()
        .map(|p| {
            let design = rover_design::study::WheelDesign {
                radius_m: p.1,
                width_m: p.2,
                grousers: spec.initial.grousers,
            };
            let mut by = vec![
                (spec.formulation, qs.evaluate(&design)),
                (ospec.formulation, oev.evaluate(&design)),
            ];
            by.sort_by_key(|(f, _)| f.name());
            SeedWheel {
                name: p.0.to_string(),
                design,
                by_formulation: by,
            }
        })
        .collect();
    Ok((
        Some(FormulationRun {
            initial: oev.evaluate(&ospec.initial),
            spec: ospec,
            optimization,
        }),
        seed_wheels,
    ))
}

/// Run a study's stages and write its outputs; returns them.
pub fn run_study(study: &LoadedStudy, stages: Stages, a: &StudyArgs) -> Result<StudyOutputs> {
    let spec = &study.spec;
    let out = &study.out_dir;
    // One run per output directory: the lock is held until the outputs are written.
    let run_dir = rover_io::run::RunDir::acquire(out)?;
    let run_id = run_dir.run_id().to_string();
    // Never two runs' outputs in one directory: refuse (or, with --replace, clear) the
    // outputs of a run this one would not rewrite, before any work.
    for p in rover_io::study::outdir::prepare(out, stages.command(), a.replace)? {
        tracing::info!(replaced = %p.display(), "--replace: the previous run's output goes when this run's is swapped in");
    }
    let stamp = fingerprint::stamp(spec, &run_id);
    let pool = super::pool(a.threads)?;
    let threads = pool.current_num_threads();
    let mut timings = Vec::new();
    let t_all = Instant::now();
    let outputs = pool.install(|| -> Result<StudyOutputs> {
        let t = Instant::now();
        let sp = spinner(a.quiet, "site power");
        let qs = DesignEvaluator::new(spec, Fidelity::QuasiStatic)?;
        let power_by_state: Vec<(String, f64)> = spec
            .states
            .iter()
            .zip(&qs.ctx.power_obtained_w)
            .map(|(s, p)| (s.name.clone(), *p))
            .collect();
        let power_curves = spec
            .states
            .iter()
            .map(|s| Ok((s.name.clone(), power_curve(spec, s)?)))
            .collect::<Result<Vec<_>>>()?;
        sp.finish_and_clear();
        timings.push(("site power".to_string(), t.elapsed().as_secs_f64()));

        let sensitivity = match (&spec.sensitivity, stages) {
            (Some(settings), Stages::All | Stages::Sensitivity) => {
                let t = Instant::now();
                let sp = spinner(a.quiet, "sensitivity");
                let r = rover_design::study::analyse(&qs.ctx, settings)?;
                sp.finish_and_clear();
                timings.push(("sensitivity".to_string(), t.elapsed().as_secs_f64()));
                Some(r)
            }
            _ => None,
        };

        let evaluator = match spec.optimization_fidelity {
            Fidelity::QuasiStatic => qs.clone(),
            Fidelity::Dynamic => DesignEvaluator::new(spec, Fidelity::Dynamic)?,
        };
        let initial = evaluator.evaluate(&spec.initial);
        let optimization = match stages {
            Stages::All | Stages::Optimize => {
                let t = Instant::now();
                let r = optimize(
                    spec,
                    &evaluator,
                    Some(&out.join("checkpoint.json")),
                    Some(&stamp),
                    a.resume,
                    a.quiet,
                )?;
                timings.push((
                    format!("optimization ({})", spec.optimization_fidelity.name()),
                    t.elapsed().as_secs_f64(),
                ));
                Some(r)
            }
            Stages::Sensitivity => None,
        };

        let chosen = optimization
            .as_ref()
            .and_then(|o| o.chosen.as_ref())
            .map(|c| rover_design::study::WheelDesign {
                radius_m: c.radius_m,
                width_m: c.width_m,
                grousers: spec.initial.grousers,
            });
        let scenarios = if stages == Stages::All && spec.scenarios.enabled {
            let t = Instant::now();
            let sp = spinner(a.quiet, "scenarios (multibody simulator)");
            let r = run_scenarios(spec, chosen.as_ref())?;
            sp.finish_and_clear();
            timings.push(("scenarios".to_string(), t.elapsed().as_secs_f64()));
            r
        } else {
            Vec::new()
        };
        // The other formulation, quasi-static, and the seed's wheels under both.
        let (other, seed_wheels) = if stages == Stages::All && !a.no_compare {
            let t = Instant::now();
            let sp = spinner(a.quiet, "the other formulation");
            let r = compare_formulations(a, spec, &qs)?;
            sp.finish_and_clear();
            timings.push((
                "other formulation (quasi-static)".to_string(),
                t.elapsed().as_secs_f64(),
            ));
            r
        } else {
            (None, Vec::new())
        };
        let testbed = if stages == Stages::All && spec.testbed.enabled {
            let t = Instant::now();
            let sp = spinner(a.quiet, "testbed verification and calibration");
            let r = verify_testbed(spec)?;
            sp.finish_and_clear();
            timings.push(("testbed".to_string(), t.elapsed().as_secs_f64()));
            Some(r)
        } else {
            None
        };
        Ok(StudyOutputs {
            spec: spec.clone(),
            source: study.source.display().to_string(),
            power_by_state,
            power_curves,
            initial,
            sensitivity,
            optimization,
            scenarios,
            testbed,
            timings_s: Vec::new(),
            threads,
            run_id: run_id.clone(),
            other,
            seed_wheels,
            command: stages.command(),
        })
    })?;
    let mut outputs = outputs;
    timings.push(("total".to_string(), t_all.elapsed().as_secs_f64()));
    outputs.timings_s = timings;
    let opt_wall = outputs
        .timings_s
        .iter()
        .find(|(k, _)| k.starts_with("optimization"))
        .map_or(0.0, |x| x.1);
    let t = Instant::now();
    write_outputs(out, &outputs, opt_wall).context("writing the outputs")?;
    tracing::info!(seconds = t.elapsed().as_secs_f64(), "outputs written");
    drop(run_dir);
    Ok(outputs)
}

fn print_summary(o: &StudyOutputs, out: &Path) {
    println!("{}", o.spec.name);
    println!("  formulation {}", o.spec.formulation.name());
    let line = |name: &str, r: f64, b: f64, m: &rover_design::study::DesignMetrics| {
        println!(
            "  {name:<10}  r {:6.4} m  b {:6.4} m  b/(2r) {:5.3}  tractive coefficient {:7.4}  capability {:7.4}  power margin {:8.3} W  mobility mass {:6.3} kg",
            r,
            b,
            b / (2.0 * r),
            m.tractive_coefficient(),
            m.capability(),
            m.power_margin_w(),
            m.mobility_mass_kg()
        );
    };
    if let Ok(m) = &o.initial {
        line("initial", o.spec.initial.radius_m, o.spec.initial.width_m, m);
    }
    if let Some(opt) = &o.optimization {
        match (&opt.chosen, &opt.infeasible_report) {
            (Some(c), _) => line("chosen", c.radius_m, c.width_m, &c.metrics),
            (None, Some(r)) => println!("  no feasible design: {r}"),
            (None, None) => {}
        }
        println!("  front: {} designs", opt.front.len());
    }
    if let Some(r) = &o.other
        && let Some(c) = &r.optimization.chosen
    {
        line(
            &format!("chosen under the {} formulation", r.spec.formulation.name()),
            c.radius_m,
            c.width_m,
            &c.metrics,
        );
    }
    for (k, v) in &o.timings_s {
        println!("  {k:<34} {v:8.3} s");
    }
    println!("  wrote {}", out.join("report.html").display());
}

/// `rover-mdo study`.
pub fn run(c: StudyCmd) -> Result<()> {
    if c.print_default {
        print!("{DEFAULT_STUDY}");
        return Ok(());
    }
    let study = load(&c.args)?;
    let o = run_study(&study, Stages::All, &c.args)?;
    print_summary(&o, &study.out_dir);
    Ok(())
}

/// `rover-mdo sensitivity` / `rover-mdo optimize`.
pub fn run_stage(a: StudyArgs, stage: Stages) -> Result<()> {
    let study = load(&a)?;
    let o = run_study(&study, stage, &a)?;
    print_summary(&o, &study.out_dir);
    Ok(())
}

/// `rover-mdo bench study`: median wall times of the optimization stage at both fidelities
/// and of the whole study, over `repeats` runs.
pub fn bench(a: StudyArgs, repeats: usize) -> Result<()> {
    let study = load(&a)?;
    let pool = super::pool(a.threads)?;
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mut rows = Vec::new();
    let load = || std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!(
        "threads: {}, formulation {}, load average at the start: {}",
        pool.current_num_threads(),
        study.spec.formulation.name(),
        load().split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
    for fid in [Fidelity::QuasiStatic, Fidelity::Dynamic] {
        let reps = if fid == Fidelity::Dynamic {
            repeats.min(3)
        } else {
            repeats
        };
        let mut times = Vec::new();
        for _ in 0..reps.max(1) {
            let t = Instant::now();
            pool.install(|| -> Result<()> {
                let ev = DesignEvaluator::new(&study.spec, fid)?;
                optimize(&study.spec, &ev, None, None, false, true)?;
                Ok(())
            })?;
            times.push(t.elapsed().as_secs_f64());
        }
        let row = (
            format!("optimization ({}), {} runs", fid.name(), times.len()),
            median(times),
        );
        println!("{:<44} median {:9.3} s", row.0, row.1);
        rows.push(row);
    }
    let mut times = Vec::new();
    let dir = std::env::temp_dir().join(format!("rover-mdo-bench-{}", std::process::id()));
    let mut whole = study.clone();
    whole.out_dir = dir.clone();
    let args = StudyArgs {
        quiet: true,
        resume: false,
        ..a.clone()
    };
    for _ in 0..repeats.clamp(1, 3) {
        let t = Instant::now();
        run_study(&whole, Stages::All, &args)?;
        times.push(t.elapsed().as_secs_f64());
    }
    let _ = std::fs::remove_dir_all(&dir);
    let row = (format!("whole study, {} runs", times.len()), median(times));
    println!("{:<44} median {:9.3} s", row.0, row.1);
    rows.push(row);
    println!(
        "load average at the end: {}",
        load().split_whitespace().take(3).collect::<Vec<_>>().join(" ")
    );
    tracing::info!(?rows, "bench study done");
    Ok(())
}
