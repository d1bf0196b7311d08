//! `rover-mdo moo run|score|bench|list`: the NSGA-II optimizer on its test problems.

use super::FormatArg;
use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use rover_design::moo::{
    Control, NoObserver, Nsga2, Nsga2Params, Nsga2State, PRESET_NAMES, Problem, TEST_PROBLEM_NAMES, TestProblem,
};
use rover_io::moo_files::{RunFile, read_checkpoint, read_run_csv, write_checkpoint, write_run_csv};
use rover_io::{Cell, Table};
use std::path::PathBuf;
use std::time::Instant;

/// `rover-mdo moo ...`
#[derive(Debug, Args)]
pub struct MooArgs {
    #[command(subcommand)]
    command: MooCommand,
}

#[derive(Debug, Subcommand)]
enum MooCommand {
    /// Run NSGA-II on a test problem and write the final population (nsga-front-csv/1).
    Run(Box<RunArgs>),
    /// Score result files: hypervolume and IGD against the problem's true front.
    Score {
        /// Result files written by `moo run`.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value_t = FormatArg::Table)]
        format: FormatArg,
    },
    /// Time runs (median wall time) and, with --quality, the median HV ratio over 11 seeds.
    Bench(Box<BenchArgs>),
    /// List the test problems and the parameter presets.
    List,
}

/// Operator flags; unset ones come from the preset (or the checkpoint).
#[derive(Debug, Args, Clone)]
struct OperatorFlags {
    /// Parameter preset: `pymoo` (pop 100, 250 generations, SBX p 0.9 η 15, PM η 20 p 1/n)
    /// or `seed` (Kim & Yu 2020: pop 50, 10 generations, SBX p 0.9 η 25, PM p 0.04 η 25).
    #[arg(long, default_value = "pymoo")]
    preset: String,
    /// Population size (even, ≥ 4).
    #[arg(long)]
    pop: Option<usize>,
    /// Generations, the initial population counting as the first.
    #[arg(long)]
    r#gen: Option<usize>,
    /// SBX distribution index.
    #[arg(long, allow_negative_numbers = true)]
    sbx_eta: Option<f64>,
    /// SBX probability per pair.
    #[arg(long, allow_negative_numbers = true)]
    sbx_prob: Option<f64>,
    /// Polynomial-mutation distribution index.
    #[arg(long, allow_negative_numbers = true)]
    pm_eta: Option<f64>,
    /// Polynomial-mutation probability per variable: a number or `1/n`.
    #[arg(long, allow_negative_numbers = true)]
    pm_prob_var: Option<String>,
    /// Keep duplicate offspring.
    #[arg(long)]
    no_dedup: bool,
}

impl OperatorFlags {
    /// The preset with the given flags applied.
    fn params(&self) -> Result<Nsga2Params> {
        let mut p = Nsga2Params::preset(&self.preset).ok_or_else(|| {
            anyhow!(
                "--preset '{}' is unknown; presets: {}",
                self.preset,
                PRESET_NAMES.join(", ")
            )
        })?;
        self.apply(&mut p)?;
        Ok(p)
    }

    fn apply(&self, p: &mut Nsga2Params) -> Result<()> {
        if let Some(v) = self.pop {
            p.pop_size = v;
        }
        if let Some(v) = self.r#gen {
            p.n_gen = v;
        }
        if let Some(v) = self.sbx_eta {
            p.sbx_eta = v;
        }
        if let Some(v) = self.sbx_prob {
            p.sbx_prob = v;
        }
        if let Some(v) = self.pm_eta {
            p.pm_eta = v;
        }
        if let Some(v) = &self.pm_prob_var {
            p.pm_prob_var = if v.trim() == "1/n" {
                None
            } else {
                Some(
                    v.trim()
                        .parse()
                        .with_context(|| format!("--pm-prob-var '{v}' is neither a number nor 1/n"))?,
                )
            };
        }
        if self.no_dedup {
            p.eliminate_duplicates = false;
        }
        Ok(())
    }
}

#[derive(Debug, Args)]
struct RunArgs {
    /// Test problem (see `moo list`); with --resume, taken from the checkpoint.
    problem: Option<String>,
    #[command(flatten)]
    ops: OperatorFlags,
    /// Seed of the run.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads for the evaluations (default: all cores). Results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Write the full state to this JSON file after every generation (atomic).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Continue the run saved in this checkpoint (bit-identical to an uninterrupted run);
    /// --gen may extend it, other operator flags must agree with it.
    #[arg(long)]
    resume: Option<PathBuf>,
    /// Output directory: writes the result as `front.csv` (nsga-front-csv/1) there
    /// (created if missing).
    #[arg(long, required_unless_present = "csv")]
    out: Option<PathBuf>,
    /// Result file (nsga-front-csv/1), instead of `--out`'s `front.csv`.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Debug, Args)]
struct BenchArgs {
    /// Test problem to time.
    #[arg(long, default_value = "zdt1")]
    problem: String,
    #[command(flatten)]
    ops: OperatorFlags,
    /// Timed runs (seeds 1..=runs); the median is reported.
    #[arg(long, default_value_t = 11)]
    runs: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Also report the median HV ratio over seeds 1–11 of the acceptance table (ZDT1–3 at
    /// 100 × 250, BNH, TNK, SRN at 50 × 100).
    #[arg(long)]
    quality: bool,
    /// Output format.
    #[arg(long, value_enum, default_value_t = FormatArg::Table)]
    format: FormatArg,
}

/// Run `moo`.
pub fn run(args: MooArgs) -> Result<()> {
    match args.command {
        MooCommand::Run(a) => run_cmd(*a),
        MooCommand::Score { files, format } => score_cmd(&files, format),
        MooCommand::Bench(a) => bench_cmd(*a),
        MooCommand::List => {
            let mut t = Table::new(["problem", "n_var", "n_obj", "n_constr", "true_hv"]);
            for name in TEST_PROBLEM_NAMES {
                let p = TestProblem::new(name).expect("listed");
                t.push(vec![
                    name.into(),
                    p.n_var().into(),
                    p.n_obj().into(),
                    p.n_constr().into(),
                    p.published_true_hv().into(),
                ]);
            }
            print!("{}", t.to_text());
            println!("presets: {}", PRESET_NAMES.join(", "));
            Ok(())
        }
    }
}

fn problem_by_name(name: &str) -> Result<TestProblem> {
    TestProblem::new(name).ok_or_else(|| {
        anyhow!(
            "problem '{name}' is unknown; test problems: {}",
            TEST_PROBLEM_NAMES.join(", ")
        )
    })
}

fn run_cmd(a: RunArgs) -> Result<()> {
    let out = super::output_file(a.out.as_deref(), a.csv.as_deref(), "front.csv", "--csv")?
        .context("moo run: give --out DIR or --csv FILE")?;
    let (problem, params, start) = match &a.resume {
        Some(path) => {
            let state = read_checkpoint(path).context("--resume")?;
            if let Some(p) = &a.problem
                && !p.eq_ignore_ascii_case(&state.problem)
            {
                bail!("--resume: checkpoint is of problem '{}', not '{p}'", state.problem);
            }
            let mut params = state.params.clone();
            a.ops.apply(&mut params)?;
            if !params.same_operators(&state.params) {
                bail!("--resume: only --gen may change the operators of a checkpointed run");
            }
            (problem_by_name(&state.problem)?, params, Some(state))
        }
        None => {
            let name = a
                .problem
                .as_deref()
                .ok_or_else(|| anyhow!("name a PROBLEM or give --resume"))?;
            (problem_by_name(name)?, a.ops.params()?, None)
        }
    };
    let algo = Nsga2::new(params.clone()).context("NSGA-II parameters")?;
    let bar = if a.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::new(params.n_gen as u64)
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} generations {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let mut failure: Option<anyhow::Error> = None;
    let mut observer = |s: &Nsga2State| {
        let front = s.front().len();
        let feasible = s.population.iter().filter(|m| m.is_feasible()).count();
        tracing::info!(
            generation = s.generation,
            n_eval = s.n_eval,
            front,
            feasible,
            "generation done"
        );
        bar.set_position(s.generation as u64);
        bar.set_message(format!("front {front}, feasible {feasible}"));
        if let Some(cp) = &a.checkpoint
            && let Err(e) = write_checkpoint(cp, s)
        {
            failure = Some(anyhow::Error::new(e).context("--checkpoint"));
            return Control::Stop;
        }
        Control::Continue
    };
    let t0 = Instant::now();
    let pool = super::pool(a.threads)?;
    let state = pool.install(|| match start {
        Some(s) => algo.resume(&problem, s, &mut observer),
        None => algo.run(&problem, a.seed, &mut observer),
    })?;
    let wall_s = t0.elapsed().as_secs_f64();
    bar.finish_and_clear();
    if let Some(e) = failure {
        return Err(e);
    }
    write_run_csv(&out, &RunFile::from_state(&state, wall_s)).with_context(|| out.display().to_string())?;
    let score = problem.scorer().score(&state.feasible_objectives());
    eprintln!(
        "{}: {} generations, {} evaluations in {:.3} s; HV ratio {:.5}; wrote {}",
        state.problem,
        state.generation,
        state.n_eval,
        wall_s,
        score.hv_ratio,
        out.display()
    );
    Ok(())
}

fn score_cmd(files: &[PathBuf], format: FormatArg) -> Result<()> {
    let mut t = Table::new([
        "file",
        "problem",
        "n_feasible",
        "hv",
        "true_hv",
        "hv_ratio",
        "igd",
        "igd_normalized",
    ]);
    let mut scorers: Vec<(String, rover_design::moo::Scorer)> = Vec::new();
    for path in files {
        let run = read_run_csv(path)?;
        let name = run
            .meta("problem")
            .ok_or_else(|| anyhow!("{}: no '# problem:' line", path.display()))?
            .to_string();
        let problem = problem_by_name(&name).with_context(|| path.display().to_string())?;
        if run.n_obj != problem.n_obj() || run.n_var != problem.n_var() {
            bail!(
                "{}: {} variables and {} objectives, but {name} has {} and {}",
                path.display(),
                run.n_var,
                run.n_obj,
                problem.n_var(),
                problem.n_obj()
            );
        }
        if !scorers.iter().any(|(n, _)| *n == name) {
            scorers.push((name.clone(), problem.scorer()));
        }
        let scorer = &scorers.iter().find(|(n, _)| *n == name).expect("just added").1;
        let f = run.feasible_objectives();
        let s = scorer.score(&f);
        t.push(vec![
            path.display().to_string().into(),
            name.into(),
            f.len().into(),
            s.hv.into(),
            scorer.true_hv.into(),
            s.hv_ratio.into(),
            s.igd.into(),
            s.igd_normalized.into(),
        ]);
    }
    print!("{}", t.render(format.into()));
    Ok(())
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn bench_cmd(a: BenchArgs) -> Result<()> {
    if a.runs == 0 || a.runs > 1000 {
        bail!("--runs = {} is out of range: valid range is [1, 1000]", a.runs);
    }
    let pool = super::pool(a.threads)?;
    let problem = problem_by_name(&a.problem)?;
    let algo = Nsga2::new(a.ops.params()?)?;
    let p = algo.params().clone();
    // One untimed warm-up run, then the timed ones.
    pool.install(|| algo.run(&problem, 0, &mut NoObserver))?;
    let mut times = Vec::new();
    for seed in 1..=a.runs {
        let t0 = Instant::now();
        pool.install(|| algo.run(&problem, seed, &mut NoObserver))?;
        times.push(t0.elapsed().as_secs_f64());
    }
    let (lo, hi) = (
        times.iter().copied().fold(f64::INFINITY, f64::min),
        times.iter().copied().fold(0.0, f64::max),
    );
    let mut t = Table::new([
        "problem", "pop_size", "n_gen", "runs", "threads", "median_s", "min_s", "max_s",
    ]);
    t.push(vec![
        a.problem.clone().into(),
        p.pop_size.into(),
        p.n_gen.into(),
        (a.runs as usize).into(),
        pool.current_num_threads().into(),
        median(&mut times).into(),
        Cell::Num(lo),
        Cell::Num(hi),
    ]);
    print!("{}", t.render(a.format.into()));
    if a.quality {
        let mut q = Table::new([
            "problem",
            "pop_size",
            "n_gen",
            "seeds",
            "median_hv_ratio",
            "min_hv_ratio",
            "max_hv_ratio",
        ]);
        for (name, pop, n_gen) in [
            ("zdt1", 100, 250),
            ("zdt2", 100, 250),
            ("zdt3", 100, 250),
            ("bnh", 50, 100),
            ("tnk", 50, 100),
            ("srn", 50, 100),
            ("osy", 100, 250),
        ] {
            let prob = problem_by_name(name)?;
            let scorer = prob.scorer();
            let algo = Nsga2::new(Nsga2Params {
                pop_size: pop,
                n_gen,
                ..Nsga2Params::default()
            })?;
            let mut r: Vec<f64> = (1..=11u64)
                .map(|seed| {
                    let s = pool.install(|| algo.run(&prob, seed, &mut NoObserver))?;
                    Ok(scorer.score(&s.feasible_objectives()).hv_ratio)
                })
                .collect::<Result<_>>()?;
            let (lo, hi) = (
                r.iter().copied().fold(f64::INFINITY, f64::min),
                r.iter().copied().fold(0.0, f64::max),
            );
            q.push(vec![
                name.into(),
                pop.into(),
                n_gen.into(),
                11usize.into(),
                median(&mut r).into(),
                Cell::Num(lo),
                Cell::Num(hi),
            ]);
        }
        print!("{}", q.render(a.format.into()));
    }
    Ok(())
}
