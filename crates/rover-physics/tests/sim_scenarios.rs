//! The seed's driving states (issue 6 acceptance 3), the drive off (acceptance 4) and
//! determinism (acceptance 5).

mod sim_common;

use rover_physics::sim::Drive;
use sim_common::{preset, rel, run, shortened};

/// A free rover (wheel speeds servoed to the commanded body speed, no drawbar load) must
/// carry the weight component m g sin θ along the slope with its wheels: more slip and more
/// torque climbing, less descending. 120 s: the speed loop settles within ~20 s and the
/// torque is steady after.
#[test]
fn climbing_raises_and_descending_lowers_the_wheel_torque_of_a_free_rover() {
    let torque = |name: &str| {
        let (rover, wt, mut sc, ground) = shortened(name, 120.0, 40.0);
        sc.drive = Drive::Speed { speed_m_s: 0.05 };
        let s = run(&rover, &wt, &ground, &sc).summary;
        assert!(rel(s.mean_speed_m_s, 0.05) < 0.01, "{name}: speed {}", s.mean_speed_m_s);
        (s.torque_mean_nm, s.slip_mean)
    };
    let (flat, flat_slip) = torque("flat");
    let (climb, climb_slip) = torque("climb-2.2");
    let (descend, descend_slip) = torque("descend-2.2");
    eprintln!(
        "free rover: mean torque flat {flat} climb {climb} descend {descend} N m; slip {flat_slip} {climb_slip} {descend_slip}"
    );
    assert!(climb > flat * 1.1, "climb {climb} vs flat {flat}");
    assert!(descend < flat * 0.9, "descend {descend} vs flat {flat}");
    assert!(climb_slip > flat_slip && flat_slip > descend_slip);
}

/// Under the seed's slip hold (every wheel held at λ = 0.2, the speed held by a drawbar
/// load, as on a traction testbed) the wheels see the same slip and nearly the same load on
/// a 2.2° slope, so their torque barely changes (the seed's §5.1.3 reports it "slightly
/// decreased" climbing); the slope's weight component goes to the drawbar load instead:
/// it drops by m g sin θ climbing and rises by as much descending.
#[test]
fn under_the_slip_hold_the_drawbar_load_takes_the_slope() {
    let run_preset = |name: &str| {
        let (rover, wt, sc, ground) = shortened(name, 60.0, 20.0);
        run(&rover, &wt, &ground, &sc).summary
    };
    let flat = run_preset("flat");
    let climb = run_preset("climb-2.2");
    let descend = run_preset("descend-2.2");
    let mg_sin = 20.0 * 1.625 * 2.2f64.to_radians().sin();
    eprintln!(
        "slip hold: torque flat {} climb {} descend {}; drawbar {} {} {}; m g sin θ {mg_sin}",
        flat.torque_mean_nm,
        climb.torque_mean_nm,
        descend.torque_mean_nm,
        flat.drawbar_load_mean_n,
        climb.drawbar_load_mean_n,
        descend.drawbar_load_mean_n
    );
    // The wheels' pull changes by the cos θ of the load (0.07 %) and the load shift; the
    // weight component is 1.25 N out of a 9.8 N pull. 2 % of it covers the first.
    assert!(rel(flat.drawbar_load_mean_n - climb.drawbar_load_mean_n, mg_sin) < 0.02);
    assert!(rel(descend.drawbar_load_mean_n - flat.drawbar_load_mean_n, mg_sin) < 0.02);
    assert!(rel(climb.torque_mean_nm, flat.torque_mean_nm) < 0.01);
    assert!(rel(descend.torque_mean_nm, flat.torque_mean_nm) < 0.01);
}

/// The 2.2° side slope, the full 600 s preset: the bound on |cross-track error| over the
/// whole run, start-up included. With slip compensation the rover holds the line to 7.6 mm:
/// the largest error comes at t ≈ 14 s, while the crab angle (0.94° at steady state) builds
/// up through its 2 s filter and the yaw-rate integrator; it has decayed below 0.1 mm by
/// t = 100 s and is ~1e-9 m in the second half. The test bound, 1 cm, leaves 30 % for
/// changes of the contact model. Without compensation the same rover drifts further, which
/// shows that the compensation works.
#[test]
fn side_slope_cross_track_error_stays_bounded() {
    let (rover, wt, mut sc, ground) = preset("side-2.2");
    sc.output_every_s = sc.dt_s;
    let out = run(&rover, &wt, &ground, &sc);
    let s = &out.summary;
    let max_after = |t0: f64| {
        out.rows
            .iter()
            .filter(|r| r.t_s >= t0)
            .map(|r| r.cross_track_m.abs())
            .fold(0.0, f64::max)
    };
    let (whole, tail_max) = (max_after(0.0), max_after(300.0));
    eprintln!(
        "side-2.2: cross-track max {whole} m over the run, {} m after settling, rms {} m, max over the second half {tail_max} m",
        s.cross_track_max_m, s.cross_track_rms_m
    );
    assert!(whole < 0.01, "{whole}");
    assert!(tail_max < 1e-3, "{tail_max}");
    assert!(rel(s.distance_m, 30.0) < 0.01);

    let (rover, wt, mut sc, ground) = shortened("side-2.2", 120.0, 20.0);
    sc.controller.slip_compensation = false;
    let off = run(&rover, &wt, &ground, &sc).summary;
    eprintln!(
        "without compensation: cross-track max {} m, rms {} m",
        off.cross_track_max_m, off.cross_track_rms_m
    );
    assert!(off.cross_track_rms_m > 2.0 * s.cross_track_rms_m);
}

/// Motors off on flat ground, starting at 0.05 m/s: the soil's compaction resistance stops
/// the rover, and its mechanical energy (kinetic + gravitational, `Row::energy_j`) never
/// rises by more than the stated tolerance from one step to the next.
#[test]
fn with_the_drive_off_the_rover_comes_to_rest_and_never_gains_energy() {
    let (rover, wt, mut sc, ground) = shortened("flat", 20.0, 10.0);
    sc.drive = Drive::Off {
        initial_speed_m_s: 0.05,
    };
    sc.output_every_s = sc.dt_s;
    let out = run(&rover, &wt, &ground, &sc);
    let e0 = out.rows[0].energy_j;
    let kinetic0 = 0.5 * 20.0 * 0.05f64.powi(2);
    let mut rise_max: f64 = 0.0;
    let mut e_max: f64 = f64::NEG_INFINITY;
    for w in out.rows.windows(2) {
        rise_max = rise_max.max(w[1].energy_j - w[0].energy_j);
        e_max = e_max.max(w[1].energy_j);
    }
    let speed_tail = out
        .rows
        .iter()
        .filter(|r| r.t_s >= 5.0)
        .map(|r| r.vel_body_m_s[0].hypot(r.vel_body_m_s[1]))
        .fold(0.0, f64::max);
    let stop = out.rows.iter().find(|r| r.vel_body_m_s[0].abs() < 1e-4).map(|r| r.t_s);
    eprintln!(
        "drive off: E0 {e0} J (kinetic {kinetic0} J), final {} J, largest step rise {rise_max:e} J, max E {e_max} J, speed after 5 s < {speed_tail:e} m/s, stopped at {stop:?} s",
        out.rows.last().unwrap().energy_j
    );
    assert!(speed_tail < 1e-4, "{speed_tail}");
    assert!(e_max <= e0 + 1e-3 * kinetic0, "{e_max} vs {e0}");
    assert!(rise_max <= 1e-3 * kinetic0, "{rise_max}");
    let end = out.rows.last().unwrap();
    assert!(end.energy_j < e0 - 0.9 * kinetic0);
}

/// Same scenario twice: bit-identical time series and summary. The side slope exercises
/// the controller and every force; 60 s is enough to reach the steady crab.
#[test]
fn the_same_scenario_twice_gives_bit_identical_outputs() {
    let (rover, wt, sc, ground) = shortened("side-2.2", 60.0, 20.0);
    let a = run(&rover, &wt, &ground, &sc);
    let b = run(&rover, &wt, &ground, &sc);
    assert_eq!(a, b);
    // PartialEq on f64 identifies 0.0 and -0.0: compare the bits through the JSON text too.
    let bits = |o: &rover_physics::sim::Output| -> Vec<u64> {
        let mut v: Vec<u64> = Vec::new();
        for r in &o.rows {
            v.extend(r.pos_m.iter().map(|x| x.to_bits()));
            v.extend(
                [r.roll_rad, r.pitch_rad, r.yaw_rad, r.energy_j]
                    .iter()
                    .map(|x| x.to_bits()),
            );
            for w in &r.wheels {
                v.extend(
                    [w.sinkage_m, w.fx_n, w.fy_n, w.fz_n, w.torque_nm, w.power_w]
                        .iter()
                        .map(|x| x.to_bits()),
                );
            }
        }
        v
    };
    assert_eq!(bits(&a), bits(&b));
}

/// Regression: a rover that stalled kept simulating every remaining step. The free
/// reference rover on KLS-1 still climbs 35° (at slip 0.92), but not 40°: its wheels spin at
/// slip 1 while it creeps back at ~5 mm/s. It has stopped for good as soon as the watch
/// begins (t = 5 s), and the run ends `STALL_S` later, the summary saying so.
#[test]
fn regression_a_stalled_rover_ends_the_run() {
    use rover_physics::sim::{Plane, STALL_S, Stop};
    let (rover, wt, mut sc, _) = shortened("flat", 300.0, 5.0);
    sc.drive = Drive::Speed { speed_m_s: 0.05 };
    // Steering held (no yaw-rate command) so that the rover does not turn downhill.
    sc.controller.max_yaw_rate_rad_s = 1e-9;
    let steep = Plane::inclined(40f64.to_radians(), std::f64::consts::FRAC_PI_2).unwrap();
    let out = run(&rover, &wt, &steep, &sc);
    let s = &out.summary;
    eprintln!(
        "40° climb: stopped {:?} at {:?} s, {:?} m; ends at {} s after {} steps; distance {} m, mean speed {} m/s, slip {}; {:?}",
        s.stopped,
        s.stopped_at_s,
        s.stopped_at_m,
        s.duration_s,
        s.steps,
        s.distance_m,
        s.mean_speed_m_s,
        s.slip_mean,
        s.stop_note
    );
    assert_eq!(s.stopped, Some(Stop::Stalled));
    assert!(!s.stopped_by_rock);
    let t = s.stopped_at_s.unwrap();
    assert!((5.0..60.0).contains(&t), "{t}");
    let end = out.rows.last().unwrap().t_s;
    assert!(end >= t + STALL_S && end < t + STALL_S + 2.0 * sc.dt_s, "ends at {end}");
    assert_eq!((s.duration_s, s.steps), (end, (end / sc.dt_s).round() as usize));
    assert!(s.stop_note.as_deref().unwrap().contains("stalled"));
    assert_eq!(s.mission_distance_m, s.distance_m);
    // Without the early end (the design study's fixed-length runs) the run lasts its whole
    // duration and still reports the stop.
    sc.stop_early = false;
    sc.duration_s = 30.0;
    let whole = run(&rover, &wt, &steep, &sc).summary;
    assert_eq!((whole.duration_s, whole.stopped, whole.stop_note), (30.0, None, None));
    assert_eq!(whole.stopped_at_s, Some(t));
}
