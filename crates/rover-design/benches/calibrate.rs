//! One wheel-model calibration on the seed's testbed points (`data/seed_testbed.csv`, eight
//! measurements at slip 0.5), as `rover-mdo wheel calibrate` runs it: KLS-1, default contact
//! parameters, Earth gravity, equal weights. Two cases: the README's K, n1 (6 degrees of
//! freedom), and φ, K, n1, keq (4), a four-parameter set these eight points still separate
//! (with a0, a1 the Jacobian is singular; c trades off against K without bound).
//!
//! `cargo bench -p rover-design --bench calibrate`

use criterion::{Criterion, criterion_group, criterion_main};
use rover_design::calibrate::{CalibParam, Calibration, TestPoint, Weights};
use rover_physics::soil::preset;
use rover_physics::wheel::ContactParams;
use std::hint::black_box;

const SEED_TESTBED: &str = include_str!("../../../data/seed_testbed.csv");

/// The file's rows. (The checked reader is `rover_io::calibration_data`, which depends on
/// this crate; the file is three rows of the documented columns, in their order.)
fn points() -> Vec<TestPoint> {
    SEED_TESTBED
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("radius_m") && !l.trim().is_empty())
        .map(|l| {
            let c: Vec<Option<f64>> = l.split(',').map(|s| s.trim().parse().ok()).collect();
            assert_eq!(c.len(), 9, "{l}");
            TestPoint::new(
                c[0].unwrap(),
                c[1].unwrap(),
                c[2].unwrap() as u32,
                c[3].unwrap(),
                c[4].unwrap(),
                c[5].unwrap(),
                c[6],
                c[7],
                c[8],
            )
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let pts = points();
    assert_eq!(pts.len(), 3);
    let cal = Calibration {
        soil: preset("kls1").unwrap(),
        contact: ContactParams::default(),
        gravity_m_s2: 9.81,
        grouser_thickness_m: 0.0,
        weights: Weights::default(),
    };
    let mut g = c.benchmark_group("calibrate");
    g.sample_size(20);
    for (name, params) in [
        (
            "seed_testbed_K_n1",
            vec![CalibParam::ShearModulus, CalibParam::SlipSinkageN1],
        ),
        (
            "seed_testbed_phi_K_n1_keq",
            vec![
                CalibParam::FrictionAngle,
                CalibParam::ShearModulus,
                CalibParam::SlipSinkageN1,
                CalibParam::Modulus,
            ],
        ),
    ] {
        // The bench times a calibration that succeeds and lowers the error.
        let r = cal.run(&pts, &params).unwrap();
        assert!(r.after.iter().zip(&r.before).all(|(a, b)| a.rmse < b.rmse), "{name}");
        g.bench_function(name, |b| {
            b.iter(|| cal.run(black_box(&pts), black_box(&params)).unwrap())
        });
    }
    g.finish();
    // A posterior of 10 000 samples of (K, n1) on the seed testbed, from the fit.
    let params = [CalibParam::ShearModulus, CalibParam::SlipSinkageN1];
    let r = cal.run(&pts, &params).unwrap();
    let start: Vec<f64> = r.fit.params.iter().map(|p| p.value).collect();
    let opts = rover_design::posterior::PosteriorOptions {
        samples: 10_000,
        ..Default::default()
    };
    let mut g = c.benchmark_group("posterior");
    g.sample_size(10);
    g.bench_function("seed_testbed_K_n1_10000", |b| {
        b.iter(|| cal.posterior(black_box(&pts), &params, &start, opts).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
