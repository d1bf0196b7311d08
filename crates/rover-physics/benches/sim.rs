//! The scenario simulator: the flat preset (reference rover, KLS-1, 600 s of rover time at
//! the preset dt = 0.05 s, 12 000 steps) on one thread, target ≤ 0.3 s; the same on the
//! wavy test surface as a 0.1 m map (the rim contact), target ≤ 1 s.

use criterion::{Criterion, criterion_group, criterion_main};
use rover_physics::rover::RoverParams;
use rover_physics::sim::{Scenario, simulate};
use rover_physics::wheel::ContactParams;
use std::hint::black_box;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let rover = RoverParams::reference().build().unwrap();
    let (sc, ground) = Scenario::preset("flat").unwrap();
    let soil = rover_physics::soil::preset("kls1").unwrap();
    let mut g = c.benchmark_group("sim");
    g.sample_size(20).measurement_time(Duration::from_secs(10));
    g.bench_function("flat_preset_600s", |b| {
        b.iter(|| {
            black_box(
                simulate(
                    &rover,
                    &soil,
                    ContactParams::default(),
                    &ground,
                    black_box(&sc),
                    &mut |_| {},
                )
                .unwrap()
                .summary,
            )
        })
    });
    // The wavy test surface of docs/terrain.md (examples/wavy.asc) on 0.1 m cells, 36 m
    // long so that 600 s at 0.05 m/s stay on it: the rim contact on a map.
    let grid = rover_physics::terrain::GridSpec::covering(-1.0, -3.0, 36.0, 6.0, 0.1).unwrap();
    let wavy = rover_physics::terrain::HeightMap::from_fn(grid, |x, y| {
        use std::f64::consts::TAU;
        0.03 * (TAU * x / 5.0).sin() + 0.02 * (TAU * y / 4.0).cos()
    })
    .unwrap();
    g.bench_function("wavy_dem_600s", |b| {
        b.iter(|| {
            black_box(
                simulate(
                    &rover,
                    &soil,
                    ContactParams::default(),
                    &wavy,
                    black_box(&sc),
                    &mut |_| {},
                )
                .unwrap()
                .summary,
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
