//! `moo run` over the whole valid domain of its numeric flags (population, generations, the
//! SBX and mutation parameters, the seed), on every test problem: the run ends with every
//! member inside the bounds and the feasible members' objectives finite, or with a named
//! error — never a panic.

use proptest::prelude::*;
use rover_design::moo::Problem;
use rover_design::moo::{NoObserver, Nsga2, Nsga2Params, TEST_PROBLEM_NAMES, TestProblem};

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn moo_runs_are_finite_or_a_named_error(
        half_pop in 2usize..24, n_gen in 1usize..6, sbx_prob in 0.0f64..=1.0, sbx_eta in 0.0f64..200.0,
        pm_eta in 0.0f64..200.0, pm_prob in proptest::option::of(0.0f64..=1.0), seed in any::<u64>(),
        problem_ix in 0usize..TEST_PROBLEM_NAMES.len(), dedup in any::<bool>(),
    ) {
        let params = Nsga2Params {
            pop_size: 2 * half_pop,
            n_gen,
            sbx_prob,
            sbx_eta,
            pm_eta,
            pm_prob_var: pm_prob,
            eliminate_duplicates: dedup,
            ..Nsga2Params::default()
        };
        let problem = TestProblem::new(TEST_PROBLEM_NAMES[problem_ix]).unwrap();
        let algo = match Nsga2::new(params) {
            Ok(a) => a,
            Err(e) => { prop_assert!(!e.to_string().is_empty()); return Ok(()); }
        };
        match algo.run(&problem, seed, &mut NoObserver) {
            Ok(s) => {
                let (lo, hi) = (problem.lower(), problem.upper());
                for m in &s.population {
                    prop_assert!(m.x.iter().zip(lo).zip(hi).all(|((x, l), h)| x >= l && x <= h), "{:?}", m.x);
                    if m.is_feasible() {
                        prop_assert!(m.f.iter().all(|v| v.is_finite()), "{:?}", m.f);
                    }
                }
            }
            Err(e) => prop_assert!(!e.to_string().contains('\n'), "{e}"),
        }
    }
}
