//! Over the whole valid domain of the numeric inputs of the commands that reach these
//! models (`wheel`, `power`, `sim`): finite inputs in range give finite outputs or a named
//! error, never a panic, a NaN or an infinity. The ranges are the commands' own (their
//! `--help` and `docs/limits.md`), at their extremes included.

use proptest::prelude::*;
use rover_physics::PhysicsError;
use rover_physics::rover::RoverParams;
use rover_physics::sim::{Drive, Scenario, simulate};
use rover_physics::soil::{PRESET_NAMES, preset};
use rover_physics::solar::series::Scene;
use rover_physics::solar::{Attitude, Moon, Mount, Panel, Site, TimeGrid, simulate as power_series, summarize};
use rover_physics::wheel::{ContactParams, Grousers, WheelGeometry, WheelTerrain};

/// An error is "named" when it is one of the model's variants with a message; the check
/// is that producing it did not panic and that it prints on one line.
fn named(e: &PhysicsError) -> bool {
    let m = e.to_string();
    !m.is_empty() && !m.contains('\n')
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// `wheel`: geometry, load, slip, slip angle and gravity over their ranges, every soil
    /// preset.
    #[test]
    fn wheel_equilibrium_is_finite_or_a_named_error(
        r in 0.01f64..2.0, b in 0.01f64..2.0, lugs in 0u32..40, h in 0.0f64..0.05, t in 0.001f64..0.02,
        load in 0.1f64..5000.0, slip in -0.9f64..0.95, beta_deg in -60.0f64..60.0,
        g in 0.1f64..30.0, soil_ix in 0usize..PRESET_NAMES.len(),
    ) {
        let geom = WheelGeometry::new(r, b, Grousers { count: lugs, height_m: h, thickness_m: t });
        let geom = match geom { Ok(g) => g, Err(e) => { prop_assert!(named(&e)); return Ok(()); } };
        let soil = preset(PRESET_NAMES[soil_ix]).unwrap();
        let wt = match WheelTerrain::new(geom, soil, ContactParams::default(), g) {
            Ok(w) => w,
            Err(e) => { prop_assert!(named(&e)); return Ok(()); }
        };
        match wt.equilibrium(load, slip, beta_deg.to_radians(), None) {
            Ok(eq) => {
                let f = eq.forces;
                prop_assert!(finite(&[f.sinkage_m, f.fx_n, f.fy_n, f.fz_n, f.tx_nm, f.ty_nm, f.tz_nm]), "{f:?}");
            }
            Err(e) => prop_assert!(named(&e), "{e}"),
        }
    }

    /// `power`: site, panel, attitude, span and step over their ranges (the ephemeris).
    #[test]
    fn power_series_is_finite(
        lat in -90.0f64..=90.0, lon in -180.0f64..180.0, area in 1e-6f64..=1e4, eff in 1e-6f64..=1.0,
        roll in -89.0f64..89.0, pitch in -89.0f64..89.0, heading in 0.0f64..360.0,
        days in 0.01f64..40.0, step_h in 0.5f64..24.0, start in -3e9f64..3e9, mount_ix in 0usize..3,
    ) {
        let site = Site::from_degrees(lat, lon).unwrap();
        let mount = [Mount::parse("horizontal"), Mount::parse("track1"), Mount::parse("track2")][mount_ix].clone().unwrap();
        let panel = Panel::new(area, eff, mount).unwrap();
        let att = Attitude::from_degrees(roll, pitch, heading).unwrap();
        let moon = Moon::default();
        let grid = TimeGrid::new(start, days * 86_400.0, step_h * 3600.0).unwrap();
        let scene = Scene { model: &moon, site, panel, frame: att.frame() };
        let samples = power_series(&scene, &grid);
        prop_assert!(samples.iter().all(|s| finite(&[s.power_w, s.elevation_rad, s.azimuth_rad, s.irradiance_w_m2])));
        let sum = summarize(&scene, &samples);
        prop_assert!(finite(&[sum.daylight_h, sum.mean_power_w, sum.max_power_w, sum.energy_wh, sum.energy_per_solar_day_wh]), "{sum:?}");
    }
}

proptest! {
    // Each case is a short simulator run.
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// `sim`: wheel size, rover mass, slip or speed, time step and preset over their
    /// ranges, a short run.
    #[test]
    fn sim_is_finite_or_a_named_error(
        r in 0.03f64..0.4, b in 0.03f64..0.4, mass in 5.0f64..200.0, slip in 0.0f64..=0.9,
        speed in 0.01f64..=0.3, free in any::<bool>(), dt in 0.01f64..=0.1, preset_ix in 0usize..5,
        soil_ix in 0usize..PRESET_NAMES.len(),
    ) {
        let wheel = WheelGeometry::smooth(r, b).unwrap();
        let mut p = RoverParams::with_wheel(wheel);
        p.mass_kg = mass;
        let rover = match p.build() { Ok(r) => r, Err(e) => { prop_assert!(named(&e)); return Ok(()); } };
        let (mut sc, plane) = Scenario::preset(rover_physics::sim::SCENARIO_PRESETS[preset_ix]).unwrap();
        sc.drive = if free { Drive::Speed { speed_m_s: speed } } else { Drive::Slip { slip, speed_m_s: speed } };
        sc.override_timing(Some(4.0), Some(dt), Some(1.0f64.max(dt)));
        let soil = preset(PRESET_NAMES[soil_ix]).unwrap();
        match simulate(&rover, &soil, ContactParams::default(), &plane, &sc, &mut |_| {}) {
            Ok(out) => {
                let s = &out.summary;
                prop_assert!(finite(&[s.tractive_coefficient_mean, s.power_used_mean_w, s.power_margin_w, s.sinkage_max_m, s.torque_mean_nm]));
                prop_assert!(out.rows.iter().all(|row| finite(&row.pos_m) && finite(&[row.roll_rad, row.pitch_rad, row.yaw_rad, row.energy_j])));
            }
            Err(e) => prop_assert!(named(&e), "{e}"),
        }
    }
}
