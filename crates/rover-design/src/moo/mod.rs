//! Multi-objective optimization: NSGA-II (Deb et al. 2002) with the operators of pymoo 0.6,
//! deterministic on any number of threads, with checkpoints, quality indicators and the
//! standard test problems. See `docs/nsga2.md`.

pub mod algorithm;
pub mod checkpoint;
pub mod indicators;
pub mod operators;
pub mod params;
pub mod problem;
pub mod problems;
pub mod rng;
pub mod survival;

pub use algorithm::{Control, Individual, NoObserver, Nsga2, Nsga2State, Observer};
pub use checkpoint::{CHECKPOINT_FORMAT, Checkpoint, RunStamp};
pub use params::{Nsga2Params, PRESET_NAMES};
pub use problem::{Evaluation, FnProblem, Problem};
pub use problems::{Score, Scorer, TEST_PROBLEM_NAMES, TestProblem};
