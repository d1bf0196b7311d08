//! The posterior means what it says: on synthetic single-wheel data drawn from the model
//! with known parameters and Gaussian noise, the 90 % posterior intervals of the fitted
//! parameters cover the truth in about 90 of 100 noise draws.
//!
//! Setup: two smooth wheels of the seed's testbed at slips 0.3 and 0.6 (four tests, twelve
//! measurements), K = 5 mm and n1 = 0.3 on KLS-1, noise of 3 % of each quantity's rms. Each
//! draw fits K and n1 by least squares, then samples the posterior from there (16 walkers,
//! 60 steps of burn-in, 60 kept: 960 samples). With 100 draws the count of covering
//! intervals is Binomial(100, 0.9) where the intervals are right: 90 ± 3; the test accepts
//! 80–98 for each parameter (beyond three standard deviations below, a real miscalibration;
//! above 98 the intervals would be far too wide).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use rover_design::calibrate::{CalibParam, Calibration, Quantity, TestPoint, Weights, predict};
use rover_design::posterior::PosteriorOptions;
use rover_physics::soil::{Soil, preset};
use rover_physics::wheel::ContactParams;

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[test]
fn posterior_90_percent_intervals_cover_the_truth_about_90_times_in_100() {
    let (k_true, n1_true) = (0.005, 0.3);
    let mut sp = preset("kls1").unwrap().params().clone();
    sp.shear_modulus_x_m = k_true;
    sp.shear_modulus_y_m = k_true;
    let truth_soil = Soil::new(sp).unwrap();
    let truth_contact = ContactParams {
        slip_sinkage_n1: n1_true,
        ..ContactParams::default()
    };
    let mut pts = Vec::new();
    for (r, b, w) in [(0.06, 0.10, 48.0), (0.09, 0.11, 80.0)] {
        for slip in [0.3, 0.6] {
            pts.push(TestPoint::new(r, b, 0, 0.0, w, slip, None, None, None));
        }
    }
    let exact = predict(&truth_soil, &truth_contact, 9.81, 0.0, &pts).unwrap();
    let rms: Vec<f64> = (0..3)
        .map(|k| (exact.iter().map(|m| m[k] * m[k]).sum::<f64>() / exact.len() as f64).sqrt())
        .collect();
    let params = [CalibParam::ShearModulus, CalibParam::SlipSinkageN1];
    let truth = [k_true, n1_true];
    let covered: Vec<[bool; 2]> = (0..100u64)
        .into_par_iter()
        .map(|draw| {
            let mut rng = ChaCha8Rng::seed_from_u64(1000 + draw);
            let mut data = pts.clone();
            for (p, m) in data.iter_mut().zip(&exact) {
                p.sinkage_m = Some(m[0] + 0.03 * rms[0] * normal(&mut rng));
                p.drawbar_pull_n = Some(m[1] + 0.03 * rms[1] * normal(&mut rng));
                p.torque_nm = Some(m[2] + 0.03 * rms[2] * normal(&mut rng));
            }
            // Start from the preset (K 1.7 mm, n1 0), as a user would.
            let cal = Calibration {
                soil: preset("kls1").unwrap(),
                contact: ContactParams::default(),
                gravity_m_s2: 9.81,
                grouser_thickness_m: 0.0,
                weights: Weights::default(),
            };
            let fit = cal.run(&data, &params).unwrap();
            let start: Vec<f64> = fit.fit.params.iter().map(|p| p.value).collect();
            let post = cal
                .posterior(
                    &data,
                    &params,
                    &start,
                    PosteriorOptions {
                        samples: 960,
                        walkers: 16,
                        burn_in: 60,
                        seed: 77 + draw,
                    },
                )
                .unwrap();
            assert_eq!(post.names.len(), 2 + Quantity::ALL.len());
            let mut out = [false; 2];
            for (k, s) in post.summaries[..2].iter().enumerate() {
                out[k] = s.q05 <= truth[k] && truth[k] <= s.q95;
            }
            out
        })
        .collect();
    for (k, name) in ["K", "n1"].iter().enumerate() {
        let n = covered.iter().filter(|c| c[k]).count();
        assert!(
            (80..=98).contains(&n),
            "{name}: the 90 % interval covered the truth in {n} of 100 draws"
        );
    }
}
