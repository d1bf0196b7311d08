//! Upper bounds on every size, count and duration a run can be asked for, and the budgets a
//! run is checked against before it starts. `docs/limits.md` lists them with the flag or
//! key each applies to and the reason for its value.
//!
//! A bound keeps a mistyped number (`--dt-s 1e-300`, `--duration-s 1e9`) from turning into
//! a run that never ends or an allocation that aborts: past it, the run is refused at once
//! with an error naming the key, the value and the bound.

use crate::error::{PhysicsError, Range, Result, short_num};

/// Longest simulated duration \[s\]: 1.5·10⁶ s (17.4 days), more than a lunar daylight
/// (14.77 days), the longest span a solar-powered drive is planned over.
pub const MAX_SIM_DURATION_S: f64 = 1.5e6;

/// Smallest simulator time step \[s\]: 10 µs, a hundredth of the smallest step the
/// convergence study of `docs/dynamics.md` needs; smaller steps only add round-off.
pub const MIN_SIM_DT_S: f64 = 1e-5;

/// Budget of time steps (duration / dt) of one simulator run: 2·10⁷, from about ten minutes
/// (a plane, 25 µs a step) to half an hour (a height map, 80 µs a step) of computing on one
/// core (`cargo bench -p rover-physics --bench sim`).
pub const MAX_SIM_STEPS: f64 = 2e7;

/// Budget of time-series rows (duration / output interval) of one run: 10⁶, about 1 GB in
/// memory with the per-wheel states of a six-wheeled rover.
pub const MAX_SIM_ROWS: f64 = 1e6;

/// Largest NSGA-II population: 10⁴; the non-dominated sort compares every pair, 10⁸
/// comparisons per generation at this size.
pub const MAX_POP_SIZE: usize = 10_000;

/// Most NSGA-II generations: 10⁶.
pub const MAX_GENERATIONS: usize = 1_000_000;

/// Budget of evaluations (population × generations) of one optimization: 10⁷, a few
/// minutes on the test problems; a design study's evaluations cost about 1 ms each, so its
/// budget is [`MAX_STUDY_EVALUATIONS`].
pub const MAX_EVALUATIONS: f64 = 1e7;

/// Budget of design evaluations of a study's optimization (population × generations): 10⁶,
/// about 20 minutes at the quasi-static fidelity on two cores.
pub const MAX_STUDY_EVALUATIONS: f64 = 1e6;

/// Budget of simulated time steps of a study's dynamic-fidelity optimization (population ×
/// generations × states × steps per evaluation): 10⁹, as many steps as fifty runs at
/// [`MAX_SIM_STEPS`].
pub const MAX_STUDY_DYNAMIC_STEPS: f64 = 1e9;

/// Most points of a one-at-a-time sensitivity sweep and most Morris trajectories: 10⁴.
pub const MAX_SWEEP_POINTS: usize = 10_000;

/// Budget of operating points of `wheel sweep` (loads × slips × slip angles): 10⁶, about a
/// minute of load equilibria; each list holds at most 10⁵ values.
pub const MAX_WHEEL_SWEEP_POINTS: f64 = 1e6;

/// Most Morris levels: 1000, far finer than the 4–8 levels of the method's usual design.
pub const MAX_MORRIS_LEVELS: usize = 1000;

/// Most worker threads per core: 4. Results do not depend on the count; past a few per
/// core threads only contend (and a million of them stall the machine).
pub const MAX_THREADS_PER_CORE: usize = 4;

/// Smallest latitude step of the energy map \[deg\]: 0.01°, 18 001 rows.
pub const MIN_LAT_STEP_DEG: f64 = 0.01;

/// Budget of Sun-position samples of the energy map (latitudes × 12 months × samples per
/// lunar day): 5·10⁷, about a minute of ephemeris on one core.
pub const MAX_MAP_SAMPLES: f64 = 5e7;

/// Largest solar panel area \[m²\]: 10⁴ m², four times the arrays of the International
/// Space Station; a rover's panel is below a few square metres.
pub const MAX_PANEL_AREA_M2: f64 = 1e4;

/// Largest length of a rover's dimensions (wheel radius and width, wheelbase, track, pivot
/// height, grouser height) \[m\]: 20 m, twice the largest vehicle ever proposed for the Moon.
pub const MAX_ROVER_LENGTH_M: f64 = 20.0;

/// Plausible rim radius of a small planetary rover's wheel \[m\]: 1 cm to 1 m. The
/// smallest rovers flown or built ride on wheels of a few centimetres' radius, Sojourner's are
/// 6.5 cm, Curiosity's 25 cm and the Apollo Lunar Roving Vehicle's 41 cm. Outside, the value
/// is computed but warned about: most often a length in millimetres given for metres.
pub const PLAUSIBLE_WHEEL_RADIUS_M: (f64, f64) = (0.01, 1.0);

/// Plausible wheel width of a small planetary rover \[m\]: 5 mm to 1 m (Sojourner's
/// wheels are 6 cm wide, Curiosity's 40 cm, the Lunar Roving Vehicle's 23 cm).
pub const PLAUSIBLE_WHEEL_WIDTH_M: (f64, f64) = (0.005, 1.0);

/// One line per wheel dimension outside its plausible range for small rovers
/// ([`PLAUSIBLE_WHEEL_RADIUS_M`], [`PLAUSIBLE_WHEEL_WIDTH_M`]), naming the key, the value and
/// the range; empty where both are plausible. Such a wheel is valid and computed; the
/// warning catches a unit slip (60 for 0.06 m).
pub fn wheel_size_warnings(radius_key: &str, radius_m: f64, width_key: &str, width_m: f64) -> Vec<String> {
    let mut out = Vec::new();
    for (key, v, (lo, hi)) in [
        (radius_key, radius_m, PLAUSIBLE_WHEEL_RADIUS_M),
        (width_key, width_m, PLAUSIBLE_WHEEL_WIDTH_M),
    ] {
        if !(lo..=hi).contains(&v) {
            out.push(format!(
                "{key} = {} m is outside the plausible range [{lo}, {hi}] m of a small rover's wheel \
                 (a length in millimetres given for metres?); computing it anyway (docs/limits.md)",
                short_num(v)
            ));
        }
    }
    out
}

/// Largest rover or wheel mass \[kg\]: 10⁵ kg.
pub const MAX_ROVER_MASS_KG: f64 = 1e5;

/// Largest text input file \[bytes\]: 64 MiB. Every study, soil, wheel, rover and scenario
/// file, CSV table (calibration and soil test data, NSGA-II runs), checkpoint and manifest is
/// read through one reader that stops here: the largest of them the tool writes (a checkpoint
/// of a 10⁴ population) is a few megabytes, and a device, a FIFO or a runaway file never
/// fills the memory.
pub const MAX_TEXT_FILE_BYTES: u64 = 64 << 20;

/// Largest DEM file \[bytes\]: 1 GiB, the file of a map at the budget of
/// [`MAX_DEM_CELLS`] in 32-bit samples several times over.
pub const MAX_DEM_FILE_BYTES: u64 = 1 << 30;

/// Bytes a height map needs per cell: its height (one `f64`) and the bicubic patch of the
/// cell (16 `f64` coefficients) the terrain queries may cache.
pub const DEM_BYTES_PER_CELL: f64 = 8.0 * 17.0;

/// Budget of cells of one height map: 3·10⁷ (a 5500 × 5500 map), 4.08·10⁹ bytes at
/// [`DEM_BYTES_PER_CELL`], half the memory of a small workstation; a header claiming more
/// cells is refused before anything is allocated.
pub const MAX_DEM_CELLS: f64 = 3e7;

/// Most rows of a calibration data file: 10⁴. Each row is one equilibrium solved at every
/// step of the fit (about 0.6 ms a row): 10⁴ rows take seconds, 2·10⁵ ran past minutes.
pub const MAX_CALIBRATION_ROWS: usize = 10_000;

/// Bytes one simulator time-series row holds in memory (a six-wheeled rover: the body and
/// per-wheel states), for the budget message of [`MAX_SIM_ROWS`].
pub const SIM_ROW_BYTES: f64 = 1000.0;

/// Budget of points of one Python batch call (the broadcast shape of its arrays): 10⁷,
/// about 1 GB of inputs and outputs at a dozen `f64` per point; larger batches are split by
/// the caller.
pub const MAX_BATCH_POINTS: f64 = 1e7;

/// Bytes a batch point needs (inputs and outputs, a dozen `f64`), for the budget message of
/// [`MAX_BATCH_POINTS`].
pub const BATCH_POINT_BYTES: f64 = 96.0;

/// Check a memory budget before allocating: `count` items of `bytes_per_item` must not
/// exceed `limit` items. The message gives the count, the bytes it would need and the limit.
pub fn within_memory_budget(field: &str, what: &str, count: f64, bytes_per_item: f64, limit: f64) -> Result<()> {
    if count <= limit {
        Ok(())
    } else {
        Err(PhysicsError::Inconsistent {
            field: field.to_string(),
            reason: format!(
                "{what} = {} would need {} bytes, over the budget of {} ({} bytes; docs/limits.md)",
                short_num(count),
                short_num(count * bytes_per_item),
                short_num(limit),
                short_num(limit * bytes_per_item),
            ),
        })
    }
}

/// Check the cells of a height map against [`MAX_DEM_CELLS`] before it is allocated.
pub fn check_dem_cells(nx: usize, ny: usize) -> Result<()> {
    let cells = nx as f64 * ny as f64;
    within_memory_budget(
        "grid",
        &format!("{nx} × {ny} cells"),
        cells,
        DEM_BYTES_PER_CELL,
        MAX_DEM_CELLS,
    )
}

/// The limits and budget of `rover-mdo sim`, for its `--help`.
pub const SIM_HELP: &str = "Limits (docs/limits.md): duration_s ≤ 1.5e6 s, dt_s ≥ 1e-5 s; \
budget of a run: 2e7 time steps (duration_s / dt_s) and 1e6 time-series rows \
(duration_s / output_every_s), checked before it starts. Rover sizes ≤ 20 m, masses ≤ 1e5 kg.";

/// The limits and budget of `rover-mdo moo`, for its `--help`.
pub const MOO_HELP: &str = "Limits (docs/limits.md): pop ≤ 10000, gen ≤ 1000000; budget of a run: \
1e7 evaluations (pop × gen), checked before it starts. --threads ≤ 4 per core.";

/// The limits and budget of the study commands, for their `--help`.
pub const STUDY_HELP: &str = "Limits (docs/limits.md): optimization.pop_size ≤ 10000, n_gen ≤ 1000000, \
sweep_points and morris_trajectories ≤ 10000; budget of a study: 1e6 design evaluations \
(pop_size × n_gen), 1e9 simulated time steps at the dynamic fidelity, 2e7 time steps and 1e6 rows \
per scenario run, checked before it starts. --threads ≤ 4 per core.";

/// The limits and budget of `rover-mdo power`, for its `--help`.
pub const POWER_HELP: &str = "Limits (docs/limits.md): panel area ≤ 1e4 m²; budget: 5e7 samples \
per series (days / step) and 5e7 Sun samples per energy map (latitudes × 12 × 29.53 d / step), \
lat-step ≥ 0.01°, checked before the run.";

/// The limits and budget of `rover-mdo wheel sweep`, for its `--help`.
pub const WHEEL_SWEEP_HELP: &str = "Limits (docs/limits.md): each of --load-n, --slip and \
--slip-angle-deg holds at most 1e5 values; budget of a sweep: 1e6 operating points \
(loads × slips × slip angles), checked before it starts.";

/// The worker-thread limit on this machine: [`MAX_THREADS_PER_CORE`] × its cores.
pub fn max_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    MAX_THREADS_PER_CORE * cores
}

/// Check a budget: `value` (what the run asks for, computed from `what`) must not exceed
/// `budget`.
pub fn within_budget(field: &str, what: &str, value: f64, budget: f64) -> Result<()> {
    if value <= budget {
        Ok(())
    } else {
        Err(PhysicsError::Inconsistent {
            field: field.to_string(),
            reason: format!(
                "{what} = {} exceeds the budget of {} (docs/limits.md)",
                short_num(value),
                short_num(budget)
            ),
        })
    }
}

/// Check the timing of a simulator run against the limits: duration, step, number of steps
/// and of output rows. `prefix` is put before the key names (`scenarios.`).
pub fn check_sim_timing(prefix: &str, duration_s: f64, dt_s: f64, output_every_s: f64) -> Result<()> {
    crate::error::check(
        &format!("{prefix}duration_s"),
        duration_s,
        Range::OpenClosed(0.0, MAX_SIM_DURATION_S),
    )?;
    crate::error::check(&format!("{prefix}dt_s"), dt_s, Range::Closed(MIN_SIM_DT_S, 0.2))?;
    within_budget(
        &format!("{prefix}dt_s"),
        "time steps duration_s / dt_s",
        (duration_s / dt_s).ceil(),
        MAX_SIM_STEPS,
    )?;
    if output_every_s.is_finite() && output_every_s > 0.0 {
        within_memory_budget(
            &format!("{prefix}output_every_s"),
            "output rows duration_s / output_every_s",
            (duration_s / output_every_s).ceil(),
            SIM_ROW_BYTES,
            MAX_SIM_ROWS,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `--help` texts quote the constants.
    #[test]
    fn help_texts_quote_the_limits() {
        let n = short_num;
        for (text, values) in [
            (
                SIM_HELP,
                vec![
                    n(MAX_SIM_DURATION_S),
                    n(MIN_SIM_DT_S),
                    n(MAX_SIM_STEPS),
                    n(MAX_SIM_ROWS),
                    n(MAX_ROVER_LENGTH_M),
                    n(MAX_ROVER_MASS_KG),
                ],
            ),
            (
                MOO_HELP,
                vec![
                    MAX_POP_SIZE.to_string(),
                    MAX_GENERATIONS.to_string(),
                    n(MAX_EVALUATIONS),
                    MAX_THREADS_PER_CORE.to_string(),
                ],
            ),
            (
                STUDY_HELP,
                vec![
                    MAX_POP_SIZE.to_string(),
                    MAX_SWEEP_POINTS.to_string(),
                    n(MAX_STUDY_EVALUATIONS),
                    n(MAX_STUDY_DYNAMIC_STEPS),
                ],
            ),
            (
                POWER_HELP,
                vec![
                    n(MAX_PANEL_AREA_M2),
                    n(MAX_MAP_SAMPLES),
                    n(crate::solar::series::MAX_SAMPLES as f64),
                    n(MIN_LAT_STEP_DEG),
                ],
            ),
        ] {
            for v in values {
                assert!(text.contains(&v), "{v} missing from {text}");
            }
        }
    }

    /// A DEM header claiming more cells than memory holds is refused with the count, the
    /// bytes and the budget.
    #[test]
    fn regression_5_a_map_larger_than_memory_is_refused_before_allocation() {
        let e = check_dem_cells(1 << 20, 1 << 20).unwrap_err().to_string();
        assert!(
            e.contains("1048576 × 1048576 cells") && e.contains("bytes") && e.contains("budget"),
            "{e}"
        );
        assert!(!e.contains('\n'));
        check_dem_cells(2000, 2000).unwrap();
    }

    /// Issue B and C: `sim --duration-s 1e300`, `--duration-s 1e9` (192 GB of rows) and
    /// `--dt-s 1e-300` (never ends) are refused before the run.
    #[test]
    fn regression_b_c_huge_durations_and_tiny_steps_are_refused() {
        for (d, dt, out) in [
            (1e300, 0.01, 1.0),
            (1e9, 0.01, 1.0),
            (60.0, 1e-300, 1.0),
            (60.0, 1e-9, 1e-9),
        ] {
            let e = check_sim_timing("", d, dt, out).unwrap_err().to_string();
            assert!(e.contains("duration_s") || e.contains("dt_s"), "{e}");
            assert!(e.len() < 200, "{e}");
        }
        let e = check_sim_timing("", 1e6, 0.01, 0.01).unwrap_err().to_string();
        assert!(e.contains("budget") && e.contains("1e8"), "{e}");
        let e = check_sim_timing("", 1e6, 0.2, 0.2).unwrap_err().to_string();
        assert!(e.contains("5e6") && e.contains("5e9 bytes") && e.contains("1e6"), "{e}");
        check_sim_timing("", 600.0, 0.01, 1.0).unwrap();
        check_sim_timing("", MAX_SIM_DURATION_S, 0.1, 10.0).unwrap();
    }
}
