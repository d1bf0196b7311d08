//! Single-wheel testbed: slip sweeps at a fixed load, and the seed's testbed wheels with
//! their measured values (seed §5.2, docs/model.md §6).

use rover_physics::PhysicsError;
use rover_physics::wheel::{Equilibrium, WheelTerrain};

/// One point of a slip sweep: the equilibrium, or why there is none (a buried wheel).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// Slip ratio λ \[-\].
    pub slip: f64,
    /// Slip angle β \[rad\].
    pub slip_angle_rad: f64,
    /// Normal load W \[N\].
    pub load_n: f64,
    /// The equilibrium, or the error of this point.
    pub result: Result<Equilibrium, PhysicsError>,
}

/// Load equilibria over a list of slips at one load and slip angle, each solve
/// warm-started from the previous solution. A point that fails (a buried wheel) is
/// reported in its [`SweepPoint::result`] and does not stop the sweep.
pub fn slip_sweep(model: &WheelTerrain, load_n: f64, slip_angle_rad: f64, slips: &[f64]) -> Vec<SweepPoint> {
    let mut warm = None;
    slips
        .iter()
        .map(|&slip| {
            let result = model.equilibrium(load_n, slip, slip_angle_rad, warm);
            warm = result.as_ref().ok().map(|e| e.forces.sinkage_m);
            SweepPoint {
                slip,
                slip_angle_rad,
                load_n,
                result,
            }
        })
        .collect()
}

/// A measured testbed point (seed §5.2.2, docs/model.md §6).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measured {
    /// Slip ratio of the measurement \[-\].
    pub slip: f64,
    /// Sinkage \[m\], where the seed gives it.
    pub sinkage_m: Option<f64>,
    /// Drawbar pull per load \[-\].
    pub dp_per_w: f64,
    /// Driving torque \[N m\].
    pub torque_nm: f64,
}

/// One of the seed's testbed wheels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TestbedWheel {
    /// Name used in tables: `initial`, `seed optimal` (the seed's reported optimum), `rover-1`.
    pub name: &'static str,
    /// Rim radius \[m\].
    pub radius_m: f64,
    /// Width \[m\].
    pub width_m: f64,
    /// Normal load on the testbed \[N\].
    pub load_n: f64,
    /// The seed's measured values at λ = 0.5.
    pub measured: Measured,
}

/// Gravity of the testbed runs: Earth \[m s⁻²\].
pub const TESTBED_GRAVITY_M_S2: f64 = 9.81;

/// Slips at which the seed ran its testbed (§5.2.1: "about 0.33, 0.5 and 0.74").
pub const TESTBED_SLIPS: [f64; 3] = [0.33, 0.5, 0.74];

/// The seed's three testbed wheels on KLS-1 (γ = 1.756 t m⁻³) with the values it measured
/// at λ = 0.5 (seed §5.2.2 and Figs. 19–21, as docs/model.md §6 tabulates them). The seed
/// gives no sinkage for rover-1.
pub const SEED_TESTBED: [TestbedWheel; 3] = [
    TestbedWheel {
        name: "initial",
        radius_m: 0.045,
        width_m: 0.06,
        load_n: 48.0,
        measured: Measured {
            slip: 0.5,
            sinkage_m: Some(0.01201),
            dp_per_w: 0.0434,
            torque_nm: 0.859,
        },
    },
    TestbedWheel {
        name: "seed optimal",
        radius_m: 0.06,
        width_m: 0.10,
        load_n: 48.0,
        measured: Measured {
            slip: 0.5,
            sinkage_m: Some(0.003533),
            dp_per_w: 0.216,
            torque_nm: 1.24,
        },
    },
    TestbedWheel {
        name: "rover-1",
        radius_m: 0.09,
        width_m: 0.11,
        load_n: 80.0,
        measured: Measured {
            slip: 0.5,
            sinkage_m: None,
            dp_per_w: 0.404,
            torque_nm: 3.074,
        },
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use rover_physics::soil::preset;
    use rover_physics::wheel::equilibrium::LOAD_TOLERANCE;
    use rover_physics::wheel::{ContactParams, WheelGeometry};

    #[test]
    fn sweep_reports_buried_points_and_goes_on() {
        let m = WheelTerrain::new(
            WheelGeometry::smooth(0.02, 0.02).unwrap(),
            preset("lunar-nominal").unwrap(),
            ContactParams::default(),
            9.81,
        )
        .unwrap();
        let pts = slip_sweep(&m, 60.0, 0.0, &[0.1, 0.5]);
        assert_eq!(pts.len(), 2);
        assert!(pts.iter().all(|p| matches!(p.result, Err(PhysicsError::Buried { .. }))));
    }

    #[test]
    fn warm_started_sweep_equals_cold_solves() {
        let m = WheelTerrain::new(
            WheelGeometry::smooth(0.06, 0.10).unwrap(),
            preset("kls1").unwrap(),
            ContactParams::default(),
            9.81,
        )
        .unwrap();
        let slips: Vec<f64> = (0..10).map(|i| i as f64 * 0.1).collect();
        for p in slip_sweep(&m, 48.0, 0.0, &slips) {
            let warm = p.result.unwrap();
            let cold = m.equilibrium(48.0, p.slip, 0.0, None).unwrap();
            let rel = (warm.forces.sinkage_m - cold.forces.sinkage_m).abs() / cold.forces.sinkage_m;
            // Both carry the load to LOAD_TOLERANCE; with d ln Fz / d ln hs ≈ 1 the sinkages
            // then agree to about twice that.
            assert!(rel < 4.0 * LOAD_TOLERANCE, "slip {}: {rel}", p.slip);
        }
    }
}
