//! `rover-mdo`: wheel and mobility–power design for solar-powered planetary rovers.

// The clap doc comments are the `--help` text, where units read as `[m]`; they are not
// links.
#![allow(rustdoc::broken_intra_doc_links)]

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Wheel and mobility–power design for solar-powered planetary rovers.
#[derive(Debug, Parser)]
#[command(name = "rover-mdo", version, about, long_about = None)]
struct Cli {
    /// Log verbosity (error, warn, info, debug, trace); `RUST_LOG` overrides it.
    #[arg(long, global = true, default_value = "warn")]
    log: String,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Soil presets and soil files.
    Soil(cmd::soil::SoilArgs),
    /// The single-wheel model: equilibrium at one operating point, or `wheel sweep`.
    Wheel(Box<cmd::wheel::WheelArgs>),
    /// The seed's single-wheel testbed: its three wheels swept over slip beside the measurements.
    Testbed(cmd::testbed::TestbedArgs),
    /// Sun position and solar panel power at a site; `power map` for the energy map.
    #[command(after_help = rover_physics::limits::POWER_HELP)]
    Power(Box<cmd::power::PowerArgs>),
    /// Multi-objective optimization (NSGA-II) on the test problems.
    #[command(after_help = rover_physics::limits::MOO_HELP)]
    Moo(cmd::moo::MooArgs),
    /// Drive a rover through a scenario (multibody dynamics on a terrain): time series,
    /// summary and plots.
    #[command(visible_alias = "simulate", after_help = rover_physics::limits::SIM_HELP)]
    Sim(Box<cmd::sim::SimArgs>),
    /// The design study (the seed's case by default): sensitivity, optimization, scenarios,
    /// testbed verification and the report.
    #[command(after_help = rover_physics::limits::STUDY_HELP)]
    Study(cmd::study::StudyCmd),
    /// The sensitivity stage of a study alone.
    #[command(after_help = rover_physics::limits::STUDY_HELP)]
    Sensitivity(cmd::study::StudyArgs),
    /// The optimization stage of a study alone.
    #[command(after_help = rover_physics::limits::STUDY_HELP)]
    Optimize(cmd::study::StudyArgs),
    /// Benchmarks: `bench study`.
    Bench(BenchArgs),
}

#[derive(Debug, clap::Args)]
struct BenchArgs {
    #[command(subcommand)]
    what: BenchWhat,
}

#[derive(Debug, Subcommand)]
enum BenchWhat {
    /// Median wall times of the optimization stage (both fidelities) and the whole study.
    Study {
        #[command(flatten)]
        args: cmd::study::StudyArgs,
        /// Runs per measurement.
        #[arg(long, default_value_t = 5)]
        repeats: usize,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    init_tracing(&cli.log);
    remove_temporaries_on_signals();
    let result = match cli.command {
        Command::Soil(a) => cmd::soil::run(a),
        Command::Wheel(a) => cmd::wheel::run(*a),
        Command::Testbed(a) => cmd::testbed::run(a),
        Command::Power(a) => cmd::power::run(*a),
        Command::Moo(a) => cmd::moo::run(a),
        Command::Sim(a) => cmd::sim::run(*a),
        Command::Study(a) => cmd::study::run(a),
        Command::Sensitivity(a) => cmd::study::run_stage(a, cmd::study::Stages::Sensitivity),
        Command::Optimize(a) => cmd::study::run_stage(a, cmd::study::Stages::Optimize),
        Command::Bench(BenchArgs {
            what: BenchWhat::Study { args, repeats },
        }) => cmd::study::bench(args, repeats),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", cmd::one_line(&e));
            ExitCode::FAILURE
        }
    }
}

/// On SIGINT or SIGTERM, remove the temporary files of the atomic writer that are in
/// flight, then exit with the status the signal would give (130, 143). The lock of an output
/// directory goes with the process.
fn remove_temporaries_on_signals() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        match signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
            Ok(mut signals) => {
                std::thread::spawn(move || {
                    if let Some(sig) = signals.forever().next() {
                        let n = rover_io::atomic::remove_in_flight();
                        let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
                        eprintln!("error: interrupted by {name}; removed {n} temporary file(s)");
                        std::process::exit(128 + sig);
                    }
                });
            }
            Err(e) => tracing::warn!(error = %e, "no clean-up on SIGINT/SIGTERM"),
        }
    }
}

fn init_tracing(level: &str) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .or_else(|_| tracing_subscriber::EnvFilter::try_new(level))
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn"));
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        // Colour codes only for a terminal: a log file or a pipe gets plain text.
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .without_time()
        .init();
}
