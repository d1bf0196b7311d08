//! Shared set-up of the simulator tests: the reference rover of docs/model.md §4 on KLS-1.

#![allow(dead_code)]

use rover_physics::rover::{Rover, RoverParams};
use rover_physics::sim::{Ground, Output, Plane, Scenario, simulate};
use rover_physics::wheel::{ContactParams, WheelTerrain};

/// The reference rover, its wheel on KLS-1 at lunar gravity, and a preset with its ground.
pub fn preset(name: &str) -> (Rover, WheelTerrain, Scenario, Plane) {
    let rover = RoverParams::reference().build().unwrap();
    let (sc, ground) = Scenario::preset(name).unwrap();
    let soil = rover_physics::soil::preset("kls1").unwrap();
    let wt = WheelTerrain::new(rover.params().wheel, soil, ContactParams::default(), sc.gravity_m_s2).unwrap();
    (rover, wt, sc, ground)
}

/// Run a scenario with no progress report, on the soil and with the contact parameters of
/// `wt`, which the tests also use for the single-wheel reference: it must be the rover's own
/// wheel at the scenario's gravity, as the simulator builds it.
pub fn run(rover: &Rover, wt: &WheelTerrain, ground: &dyn Ground, sc: &Scenario) -> Output {
    assert_eq!(
        wt.geometry(),
        &rover.params().wheel,
        "the reference model is the rover's wheel"
    );
    assert_eq!(wt.gravity_m_s2(), sc.gravity_m_s2);
    simulate(rover, wt.soil(), *wt.contact(), ground, sc, &mut |_| {}).unwrap()
}

/// A preset shortened to `duration_s`, statistics from `settle_s`.
pub fn shortened(name: &str, duration_s: f64, settle_s: f64) -> (Rover, WheelTerrain, Scenario, Plane) {
    let (rover, wt, mut sc, ground) = preset(name);
    sc.duration_s = duration_s;
    sc.settle_s = settle_s;
    (rover, wt, sc, ground)
}

/// Relative difference |a − b| / max(|a|, |b|), 0 when both are 0.
pub fn rel(a: f64, b: f64) -> f64 {
    let d = a.abs().max(b.abs());
    if d == 0.0 { 0.0 } else { (a - b).abs() / d }
}
