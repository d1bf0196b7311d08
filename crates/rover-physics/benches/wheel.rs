//! Hot paths of the wheel model: one force evaluation at a given sinkage, and one
//! load-equilibrium solve, cold and warm-started; one force evaluation with rut memory; a
//! batch of 4096 cold solves on rayon pools of 1 and 2 threads, as the Python batch calls
//! run them. Seed testbed wheel on KLS-1.

use criterion::{Criterion, criterion_group, criterion_main};
use rayon::prelude::*;
use rover_physics::soil::preset;
use rover_physics::wheel::{ContactParams, Grousers, RepetitiveLoading, WheelGeometry, WheelTerrain};
use std::hint::black_box;

fn model(grousers: bool) -> WheelTerrain {
    let g = if grousers {
        WheelGeometry::new(
            0.06,
            0.10,
            Grousers {
                count: 16,
                height_m: 0.005,
                thickness_m: 0.003,
            },
        )
        .unwrap()
    } else {
        WheelGeometry::smooth(0.06, 0.10).unwrap()
    };
    WheelTerrain::new(g, preset("kls1").unwrap(), ContactParams::default(), 9.81).unwrap()
}

fn bench(c: &mut Criterion) {
    let smooth = model(false);
    let lugged = model(true);
    let h = smooth.equilibrium(48.0, 0.5, 0.0, None).unwrap().forces.sinkage_m;
    let hl = lugged.equilibrium(48.0, 0.5, 0.0, None).unwrap().forces.sinkage_m;
    let mut g = c.benchmark_group("wheel");
    g.bench_function("forces/smooth", |b| {
        b.iter(|| smooth.forces(black_box(h), black_box(0.5), black_box(0.0)))
    });
    g.bench_function("forces/smooth_slip_angle", |b| {
        b.iter(|| smooth.forces(black_box(h), black_box(0.5), black_box(0.1)))
    });
    g.bench_function("forces/grousers", |b| {
        b.iter(|| lugged.forces(black_box(hl), black_box(0.5), black_box(0.0)))
    });
    // Rut memory: the rear wheel in the rut of the front wheel at the same load and slip.
    let rut_model = WheelTerrain::new(
        WheelGeometry::smooth(0.06, 0.10).unwrap(),
        preset("kls1").unwrap(),
        ContactParams {
            rut_memory: Some(RepetitiveLoading::default()),
            ..ContactParams::default()
        },
        9.81,
    )
    .unwrap();
    let front = rut_model.equilibrium(48.0, 0.5, 0.0, None).unwrap();
    let rut = rut_model.rut_left(&front.forces, 0.5, None);
    let hr = rut_model
        .equilibrium_in_rut(48.0, 0.5, 0.0, None, Some(&rut))
        .unwrap()
        .forces
        .sinkage_m;
    g.bench_function("forces/smooth_in_rut", |b| {
        b.iter(|| rut_model.forces_in_rut(black_box(hr), black_box(0.5), black_box(0.0), Some(black_box(&rut))))
    });
    g.bench_function("equilibrium/cold", |b| {
        b.iter(|| smooth.equilibrium(black_box(48.0), black_box(0.5), 0.0, None).unwrap())
    });
    g.bench_function("equilibrium/warm", |b| {
        // Warm start from the solution at a neighbouring slip, as a time step or a sweep does.
        let prev = smooth.equilibrium(48.0, 0.48, 0.0, None).unwrap().forces.sinkage_m;
        b.iter(|| {
            smooth
                .equilibrium(black_box(48.0), black_box(0.5), 0.0, Some(prev))
                .unwrap()
        })
    });
    g.bench_function("equilibrium/cold_grousers", |b| {
        b.iter(|| lugged.equilibrium(black_box(48.0), black_box(0.5), 0.0, None).unwrap())
    });
    g.finish();

    // The batch: slips 0.05–0.9 × loads 20–80 N, each point solved cold, in parallel.
    let n = 4096;
    let points: Vec<(f64, f64)> = (0..n)
        .map(|i| {
            (
                20.0 + 60.0 * (i / 64) as f64 / 63.0,
                0.05 + 0.85 * (i % 64) as f64 / 63.0,
            )
        })
        .collect();
    let mut g = c.benchmark_group("wheel/batch_4096");
    g.sample_size(20);
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        g.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| {
                pool.install(|| {
                    points
                        .par_iter()
                        .map(|&(w, s)| smooth.equilibrium(black_box(w), black_box(s), 0.0, None))
                        .collect::<Vec<_>>()
                })
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).measurement_time(std::time::Duration::from_secs(2)).warm_up_time(std::time::Duration::from_millis(500));
    targets = bench
}
criterion_main!(benches);
