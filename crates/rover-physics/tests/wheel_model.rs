//! Evidence for the wheel–terrain model (docs/model.md §3): convergence, invariants, limits,
//! the seed's testbed orderings, and input validation.

use proptest::prelude::*;
use rover_physics::soil::{PRESET_NAMES, Soil, preset};
use rover_physics::wheel::equilibrium::LOAD_TOLERANCE;
use rover_physics::wheel::{ContactParams, Grousers, ShearMode, WheelGeometry, WheelTerrain};
use rover_physics::{PhysicsError, wheel};

fn kls1() -> Soil {
    preset("kls1").unwrap()
}

fn smooth(r: f64, b: f64, soil: Soil, g: f64) -> WheelTerrain {
    WheelTerrain::new(WheelGeometry::smooth(r, b).unwrap(), soil, ContactParams::default(), g).unwrap()
}

fn lugged(r: f64, b: f64, count: u32, h: f64, t: f64) -> WheelGeometry {
    WheelGeometry::new(
        r,
        b,
        Grousers {
            count,
            height_m: h,
            thickness_m: t,
        },
    )
    .unwrap()
}

/// The default quadrature is within 0.1 % of a 512-node reference over the working
/// domain: sinkage up to 30 % of the outer radius (entry angles to 46°; the testbed
/// wheels sink 2–5 % of their radius), slip from −0.5 (braking) to 0.9, slip angles 0
/// and ±0.3 rad, smooth and lugged wheels, on four soils of both pressure–sinkage laws.
/// Errors are relative to the natural scales of the contact: forces against the largest
/// reference force (Fz, or Fy or Fx where it is larger), moments against rs times that force.
/// (Fx and Ty pass through zero near zero slip, where a relative error has no meaning.)
#[test]
fn default_quadrature_converges_to_a_512_node_reference_within_0_1_percent() {
    let wheels = [
        WheelGeometry::smooth(0.045, 0.06).unwrap(),
        lugged(0.06, 0.10, 16, 0.005, 0.003),
        lugged(0.09, 0.11, 24, 0.01, 0.004),
        lugged(0.2, 0.15, 8, 0.02, 0.01),
    ];
    let mut worst = 0.0f64;
    for soil_name in ["kls1", "kls1-bevameter", "lunar-nominal", "dry-sand"] {
        for g in wheels {
            for rebound in [0.0, 0.3] {
                let contact = ContactParams {
                    rebound_ratio: rebound,
                    ..ContactParams::default()
                };
                let reference = ContactParams { nodes: 512, ..contact };
                let m = WheelTerrain::new(g, preset(soil_name).unwrap(), contact, 1.625).unwrap();
                let mr = WheelTerrain::new(g, preset(soil_name).unwrap(), reference, 1.625).unwrap();
                for i in 1..=30 {
                    let hs = g.outer_radius_m() * 0.3 * (i as f64 / 30.0).powi(2);
                    for slip in [-0.5, -0.1, 0.0, 0.2, 0.5, 0.9] {
                        for beta in [0.0, 0.3, -0.3] {
                            let a = m.forces(hs, slip, beta);
                            let e = mr.forces(hs, slip, beta);
                            // Under hard braking a cohesive soil can lift a lightly loaded wheel
                            // (Fz ≈ 0, see regression_braking_on_a_cohesive_soil_can_lift_a_small_wheel)
                            // while the pull is not small: the largest force is the scale.
                            let force = e.fz_n.abs().max(e.fy_n.abs()).max(e.fx_n.abs());
                            let moment = g.outer_radius_m() * force;
                            let pairs = [
                                (a.fx_n, e.fx_n, force),
                                (a.fz_n, e.fz_n, force),
                                (a.fy_n, e.fy_n, force),
                                (a.ty_nm, e.ty_nm, moment),
                                (a.tx_nm, e.tx_nm, moment),
                                (a.tz_nm, e.tz_nm, moment),
                            ];
                            for (x, y, scale) in pairs {
                                if scale > 0.0 {
                                    let err = (x - y).abs() / scale;
                                    assert!(
                                        err < 1e-3,
                                        "{soil_name} {g:?} hs={hs} slip={slip} beta={beta}: {x} vs {y}"
                                    );
                                    worst = worst.max(err);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    assert!(worst > 0.0, "the comparison must have run");
}

/// The quadrature against a brute-force integration of the documented pieces (seed
/// eqs. 7–9, 16, 18): 200 000 midpoint panels over [θr, θf] of `stress::normal_stress`
/// (eq. 8 with the equivalent front angle in the rear region, evaluated directly), the
/// grouser equivalent stress and Janosi–Hanamoto, without slip angle, for a smooth wheel and
/// a lugged wheel with and without rim contact. The midpoint rule's error with the
/// (θf − θ)^n ends is below 1e-8 of Fz at this panel count. The 8-node sums agree to within
/// 2.5e-7 of Fz on these cases; the bound of 1e-5 of Fz leaves a margin of 40 and still
/// catches any error in how the quadrature shares stresses between nodes or splits the
/// tip and rim distributions (a misplaced rear node is off by 8 %).
#[test]
fn forces_match_a_brute_force_integration_of_eqs_8_to_18() {
    use rover_physics::soil::janosi_hanamoto;
    use rover_physics::wheel::stress::{
        Angles, entry_angle, equivalent_stress, exit_angle, max_stress_angle, normal_stress, shear_displacement_x,
    };
    let cases = [
        (WheelGeometry::smooth(0.06, 0.10).unwrap(), [0.002, 0.004, 0.01, 0.003]),
        // Lugs 10 mm high: the rim touches at the last two sinkages.
        (lugged(0.09, 0.11, 24, 0.01, 0.004), [0.004, 0.008, 0.015, 0.02]),
    ];
    let slips = [0.1, 0.5, 0.9, -0.3];
    let mut checked = 0;
    for soil_name in ["kls1", "kls1-bevameter", "dry-sand"] {
        for (g, sinkages) in cases {
            for rebound in [0.0, 0.3] {
                let contact = ContactParams {
                    rebound_ratio: rebound,
                    ..ContactParams::default()
                };
                let m = WheelTerrain::new(g, preset(soil_name).unwrap(), contact, 9.81).unwrap();
                let soil = m.soil();
                let (rs, r, b, mu) = (g.outer_radius_m(), g.radius_m(), g.width_m(), g.area_ratio());
                for (hs, slip) in sinkages.into_iter().zip(slips) {
                    let got = m.forces(hs, slip, 0.0);
                    let tip = m.contact_angles(hs, slip);
                    let hc = hs - g.grousers().height_m;
                    let rim = (g.has_grousers() && hc > 0.0).then(|| {
                        let entry = entry_angle(hc, r);
                        Angles {
                            entry,
                            max: max_stress_angle(entry, slip, contact.a0, contact.a1),
                            exit: exit_angle(hc, r, rebound),
                        }
                    });
                    let n = m.sinkage_exponent(slip);
                    let k = soil
                        .pressure_sinkage()
                        .modulus(b, n, soil.cohesion_pa(), soil.bulk_density_kg_m3() * 9.81);
                    let panels = 200_000;
                    let d = (tip.entry - tip.exit) / panels as f64;
                    let (mut fx, mut fz, mut ty) = (0.0, 0.0, 0.0);
                    for i in 0..panels {
                        let th = tip.exit + (i as f64 + 0.5) * d;
                        let sigma_tip = normal_stress(th, &tip, rs, k, n);
                        let sigma = match (g.has_grousers(), rim) {
                            (false, _) => sigma_tip,
                            (true, None) => mu * sigma_tip,
                            (true, Some(rim)) => equivalent_stress(mu, sigma_tip, normal_stress(th, &rim, r, k, n)),
                        };
                        let tau_max = soil.cohesion_pa() + sigma * soil.tan_friction();
                        let jx = shear_displacement_x(th, tip.entry, rs, slip);
                        let tau = janosi_hanamoto(tau_max, jx, soil.shear_modulus_x_m());
                        fx += d * (tau * th.cos() - sigma * th.sin());
                        fz += d * (tau * th.sin() + sigma * th.cos());
                        ty += d * tau;
                    }
                    let (fx, fz, ty) = (rs * b * fx, rs * b * fz, rs * rs * b * ty);
                    let scale = fz.abs();
                    for (what, a, e, s) in [
                        ("Fx", got.fx_n, fx, scale),
                        ("Fz", got.fz_n, fz, scale),
                        ("Ty", got.ty_nm, ty, rs * scale),
                    ] {
                        assert!(
                            (a - e).abs() < 1e-5 * s,
                            "{soil_name} {g:?} κ {rebound} hs {hs} slip {slip} {what}: {a} vs brute force {e}"
                        );
                    }
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 48);
}

/// The rate dFz/dhs the load equilibrium's Newton steps use is the derivative of the
/// normal force the model computes: central differences with a step of 1e-4 hs agree to
/// 1e-5 relative (their truncation error is below 1e-6 here; at steps near 1e-6 hs
/// rounding takes over). Smooth and lugged wheels, with and without rim contact, rebound 0
/// and 0.3, driving and braking, with and without a slip angle, both shear laws. Under a
/// shear reversal there is no rate (the equilibrium falls back to secant steps). Where the
/// braking contact is at the onset of a reversal, θf = acos(1/q) with q = vx/(rω) (hs/r = 0.1
/// at λ = −0.1 here), Fz has a kink in hs and a central difference straddles it: skipped.
#[test]
fn load_rate_is_the_derivative_of_the_normal_force() {
    let wheels = [
        WheelGeometry::smooth(0.06, 0.10).unwrap(),
        lugged(0.09, 0.11, 24, 0.01, 0.004),
    ];
    let mut compared = 0;
    for soil_name in ["kls1", "kls1-bevameter", "lunar-nominal", "dry-sand"] {
        for g in wheels {
            for (rebound, shear) in [
                (0.0, ShearMode::Resultant),
                (0.3, ShearMode::Resultant),
                (0.0, ShearMode::Independent),
            ] {
                let contact = ContactParams {
                    rebound_ratio: rebound,
                    shear,
                    ..ContactParams::default()
                };
                let m = WheelTerrain::new(g, preset(soil_name).unwrap(), contact, 1.625).unwrap();
                for hs in [0.0005, 0.002, 0.006, 0.015] {
                    for slip in [-0.5, -0.1, 0.0, 0.3, 0.9] {
                        for beta in [0.0, 0.2] {
                            let (f, rate) = m.forces_and_load_rate(hs, slip, beta);
                            assert_eq!(f, m.forces(hs, slip, beta));
                            let Some(rate) = rate else { continue };
                            let q = wheel::velocity_ratio(slip);
                            let onset = (1.0 - hs / g.outer_radius_m() - 1.0 / q).abs() < 1e-3;
                            if slip < 0.0 && onset {
                                continue;
                            }
                            let e = 1e-4 * hs;
                            let fd =
                                (m.forces(hs + e, slip, beta).fz_n - m.forces(hs - e, slip, beta).fz_n) / (2.0 * e);
                            assert!(
                                (rate - fd).abs() < 1e-5 * fd.abs(),
                                "{soil_name} {g:?} κ {rebound} hs {hs} slip {slip} β {beta}: {rate} vs {fd}"
                            );
                            compared += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(compared > 500, "only {compared} points had a rate");
    // θf = 60° under slip −0.4 (θc = acos(1/q) = 53°): jx changes sign inside the contact.
    let m = smooth(0.06, 0.10, kls1(), 1.625);
    assert_eq!(m.forces_and_load_rate(0.03, -0.4, 0.0).1, None);
    let resultant = ContactParams {
        shear: ShearMode::Resultant,
        ..ContactParams::default()
    };
    let m = WheelTerrain::new(wheels[0], kls1(), resultant, 1.625).unwrap();
    assert!(m.forces_and_load_rate(0.003, 0.3, 0.0).1.is_some());
    assert!(m.forces_and_load_rate(0.003, 0.3, 0.2).1.is_some());
}

#[test]
fn smooth_grousers_are_exactly_the_smooth_wheel() {
    for (count, h, t) in [(16, 0.0, 0.003), (0, 0.01, 0.003)] {
        let g = lugged(0.06, 0.10, count, h, t);
        let a = WheelTerrain::new(g, kls1(), ContactParams::default(), 9.81).unwrap();
        let s = smooth(0.06, 0.10, kls1(), 9.81);
        for hs in [0.0, 0.001, 0.003, 0.01] {
            for (slip, beta) in [(0.0, 0.0), (0.5, 0.2), (-0.3, -0.1)] {
                assert_eq!(a.forces(hs, slip, beta), s.forces(hs, slip, beta));
            }
        }
        assert_eq!(
            a.equilibrium(48.0, 0.5, 0.1, None).unwrap(),
            s.equilibrium(48.0, 0.5, 0.1, None).unwrap()
        );
    }
}

#[test]
fn grousers_add_traction_in_soft_soil() {
    // Lugs shear the soil at the larger radius rs and sink the rim less: more drawbar pull
    // per weight at the same load and slip.
    let l = WheelTerrain::new(
        lugged(0.06, 0.10, 16, 0.005, 0.003),
        kls1(),
        ContactParams::default(),
        9.81,
    )
    .unwrap();
    let s = smooth(0.06, 0.10, kls1(), 9.81);
    let el = l.equilibrium(48.0, 0.3, 0.0, None).unwrap();
    let es = s.equilibrium(48.0, 0.3, 0.0, None).unwrap();
    assert!(el.dp_per_w() > es.dp_per_w(), "{} vs {}", el.dp_per_w(), es.dp_per_w());
}

#[test]
fn negating_the_slip_angle_negates_fy_tx_and_tz() {
    for shear in [ShearMode::Independent, ShearMode::Resultant] {
        let contact = ContactParams {
            shear,
            ..ContactParams::default()
        };
        let m = WheelTerrain::new(lugged(0.09, 0.11, 24, 0.01, 0.004), kls1(), contact, 1.625).unwrap();
        for hs in [0.002, 0.012, 0.03] {
            for slip in [-0.4, 0.0, 0.3, 0.8] {
                for beta in [0.05, 0.3, 1.2] {
                    let p = m.forces(hs, slip, beta);
                    let q = m.forces(hs, slip, -beta);
                    assert_eq!(p.fy_n, -q.fy_n);
                    assert_eq!(p.tx_nm, -q.tx_nm);
                    assert_eq!(p.tz_nm, -q.tz_nm);
                    assert_eq!((p.fx_n, p.fz_n, p.ty_nm), (q.fx_n, q.fz_n, q.ty_nm));
                    assert!(p.fy_n < 0.0, "the lateral force opposes the lateral slip");
                }
            }
        }
    }
}

/// At zero slip and zero slip angle, the wheel is towed-free rolling: the net longitudinal
/// force is the compaction resistance, negative. Checked for the seed's optimal and
/// rover-1 wheels on KLS-1 and a 0.1 m × 0.1 m wheel on every Bekker preset with a
/// typical shear modulus (K ≥ 10 mm). With the tiny K = 1.7 mm of KLS-1's Table 1 and
/// its cohesion of 2 kPa, the rim's small zero-slip shear displacement
/// jx = r[(θf − θ) − (sin θf − sin θ)] already mobilises enough shear to outweigh the
/// compaction resistance of a small or lightly sunk wheel, and the model predicts a small
/// positive pull at zero slip (the seed's initial wheel; kls1-bevameter). See
/// docs/wheel.md.
#[test]
fn zero_slip_gives_rolling_resistance() {
    let mut cases = vec![
        (smooth(0.06, 0.10, kls1(), 9.81), 48.0),
        (smooth(0.09, 0.11, kls1(), 9.81), 80.0),
    ];
    for name in PRESET_NAMES {
        let s = preset(name).unwrap();
        if s.pressure_sinkage().name() == "bekker" && s.shear_modulus_x_m() >= 0.01 {
            cases.push((smooth(0.1, 0.1, s, 1.625), 30.0));
        }
    }
    for (m, w) in cases {
        let e = m.equilibrium(w, 0.0, 0.0, None).unwrap();
        assert!(
            e.forces.fx_n < 0.0,
            "{}: DP {} at zero slip",
            m.soil().name(),
            e.forces.fx_n
        );
    }
}

#[test]
fn braking_slip_gives_negative_shear() {
    let m = smooth(0.06, 0.10, kls1(), 9.81);
    for slip in [-0.1, -0.3, -0.7, -1.0] {
        let e = m.equilibrium(48.0, slip, 0.0, None).unwrap();
        assert!(e.forces.ty_nm < 0.0, "slip {slip}: Ty {}", e.forces.ty_nm);
        assert!(e.forces.fx_n < 0.0, "slip {slip}: Fx {}", e.forces.fx_n);
    }
}

#[test]
fn no_contact_no_force() {
    let m = smooth(0.06, 0.10, kls1(), 9.81);
    let f = m.forces(0.0, 0.5, 0.2);
    assert_eq!(
        (f.fx_n, f.fy_n, f.fz_n, f.ty_nm, f.tx_nm, f.tz_nm),
        (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    );
}

#[test]
fn normal_force_scales_with_width_for_the_lumped_law() {
    // σ = keq z^n does not depend on the width, so at fixed sinkage Fx, Fz and Ty are
    // proportional to b (without lateral slip, where bulldozing acts on the side faces).
    let a = smooth(0.06, 0.05, kls1(), 9.81).forces(0.003, 0.4, 0.0);
    let b = smooth(0.06, 0.10, kls1(), 9.81).forces(0.003, 0.4, 0.0);
    assert!((b.fz_n - 2.0 * a.fz_n).abs() < 1e-12 * b.fz_n);
    assert!((b.ty_nm - 2.0 * a.ty_nm).abs() < 1e-12 * b.ty_nm.abs());
}

/// The seed's testbed (§5.2, docs/model.md §6): KLS-1, Earth gravity, slip 0.33, 0.5, 0.74.
#[test]
fn seed_testbed_orderings_hold() {
    let initial = smooth(0.045, 0.06, kls1(), 9.81);
    let optimal = smooth(0.06, 0.10, kls1(), 9.81);
    let rover1 = smooth(0.09, 0.11, kls1(), 9.81);
    let mut last_dpw = [f64::NEG_INFINITY; 3];
    for slip in [0.33, 0.5, 0.74] {
        let i = initial.equilibrium(48.0, slip, 0.0, None).unwrap();
        let o = optimal.equilibrium(48.0, slip, 0.0, None).unwrap();
        let r = rover1.equilibrium(80.0, slip, 0.0, None).unwrap();
        assert!(
            i.forces.sinkage_m > o.forces.sinkage_m,
            "slip {slip}: initial sinks deeper"
        );
        assert!(
            i.forces.ty_nm < o.forces.ty_nm && o.forces.ty_nm < r.forces.ty_nm,
            "slip {slip}: torque order"
        );
        for (k, e) in [i, o, r].iter().enumerate() {
            assert!(e.dp_per_w() > last_dpw[k], "DP/W rises with slip");
            last_dpw[k] = e.dp_per_w();
        }
    }
}

#[test]
fn equilibrium_carries_the_load_and_warm_start_agrees() {
    let m = WheelTerrain::new(
        lugged(0.06, 0.10, 16, 0.005, 0.003),
        kls1(),
        ContactParams::default(),
        1.625,
    )
    .unwrap();
    let cold = m.equilibrium(30.0, 0.2, 0.1, None).unwrap();
    assert!((cold.forces.fz_n - 30.0).abs() <= LOAD_TOLERANCE * 30.0);
    let warm = m
        .equilibrium(30.0, 0.2, 0.1, Some(cold.forces.sinkage_m * 1.05))
        .unwrap();
    // Both within LOAD_TOLERANCE of W; with d ln Fz / d ln hs ≈ 1 the sinkages then agree
    // to about twice that, relative.
    assert!((warm.forces.sinkage_m - cold.forces.sinkage_m).abs() < 4.0 * LOAD_TOLERANCE * cold.forces.sinkage_m);
    assert!(warm.iterations <= cold.iterations);
}

#[test]
fn an_overloaded_wheel_is_reported_buried() {
    let m = smooth(0.02, 0.02, kls1(), 9.81);
    match m.equilibrium(5000.0, 0.2, 0.0, None) {
        Err(PhysicsError::Buried { load_n, max_load_n, .. }) => {
            assert_eq!(load_n, 5000.0);
            assert!(max_load_n < 5000.0 && max_load_n > 0.0);
        }
        other => panic!("expected Buried, got {other:?}"),
    }
    let msg = m.equilibrium(5000.0, 0.2, 0.0, None).unwrap_err().to_string();
    assert!(msg.contains("buried") && msg.contains("5000"), "{msg}");
}

#[test]
fn slip_sinkage_term_deepens_sinkage_with_slip() {
    // Ding et al. 2011: n = n0 + n1 λ. On KLS-1 (lumped law, z in metres, z < 1) a larger
    // exponent means less pressure at the same sinkage, so more sinkage for the same load.
    let contact = ContactParams {
        slip_sinkage_n1: 0.3,
        ..ContactParams::default()
    };
    let m = WheelTerrain::new(WheelGeometry::smooth(0.06, 0.1).unwrap(), kls1(), contact, 9.81).unwrap();
    let h = |s| m.equilibrium(48.0, s, 0.0, None).unwrap().forces.sinkage_m;
    assert!(h(0.2) < h(0.5) && h(0.5) < h(0.8));
}

fn field_of(e: &PhysicsError) -> String {
    match e {
        PhysicsError::OutOfRange { field, .. } | PhysicsError::Inconsistent { field, .. } => field.clone(),
        other => format!("{other}"),
    }
}

#[test]
fn invalid_inputs_name_field_value_and_range() {
    let m = smooth(0.06, 0.10, kls1(), 9.81);
    let cases: Vec<(PhysicsError, &str, &str)> = vec![
        (m.equilibrium(-1.0, 0.5, 0.0, None).unwrap_err(), "load_n", "-1"),
        (m.equilibrium(f64::NAN, 0.5, 0.0, None).unwrap_err(), "load_n", "NaN"),
        (m.equilibrium(48.0, 1.5, 0.0, None).unwrap_err(), "slip", "1.5"),
        (
            m.equilibrium(48.0, 0.5, 1.6, None).unwrap_err(),
            "slip_angle_rad",
            "1.6",
        ),
        (
            m.equilibrium(48.0, 0.5, 0.0, Some(0.2)).unwrap_err(),
            "warm_start_m",
            "0.2",
        ),
        (m.forces_checked(-0.001, 0.5, 0.0).unwrap_err(), "sinkage_m", "-0.001"),
        (
            WheelTerrain::new(
                WheelGeometry::smooth(0.06, 0.1).unwrap(),
                kls1(),
                ContactParams::default(),
                0.0,
            )
            .unwrap_err(),
            "gravity_m_s2",
            "0",
        ),
        (
            WheelTerrain::new(
                WheelGeometry::smooth(0.06, 0.1).unwrap(),
                kls1(),
                ContactParams {
                    rebound_ratio: 2.0,
                    ..ContactParams::default()
                },
                9.81,
            )
            .unwrap_err(),
            "rebound_ratio",
            "2",
        ),
        (
            WheelTerrain::new(
                WheelGeometry::smooth(0.06, 0.1).unwrap(),
                kls1(),
                ContactParams {
                    nodes: 1,
                    ..ContactParams::default()
                },
                9.81,
            )
            .unwrap_err(),
            "nodes",
            "1",
        ),
        (
            WheelTerrain::new(
                WheelGeometry::smooth(0.06, 0.1).unwrap(),
                kls1(),
                ContactParams {
                    a0: 0.9,
                    a1: 0.3,
                    ..ContactParams::default()
                },
                9.81,
            )
            .unwrap_err(),
            "a0, a1",
            "1.2",
        ),
        (
            WheelTerrain::new(
                WheelGeometry::smooth(0.06, 0.01).unwrap(),
                preset("kls1-bevameter").unwrap(),
                ContactParams::default(),
                9.81,
            )
            .unwrap_err(),
            "pressure_sinkage",
            "0.01",
        ),
        (WheelGeometry::smooth(-0.06, 0.1).unwrap_err(), "radius_m", "-0.06"),
    ];
    for (e, field, value) in cases {
        let msg = e.to_string();
        assert_eq!(field_of(&e), field, "{msg}");
        assert!(msg.contains(value), "{msg} should contain {value}");
        if let PhysicsError::OutOfRange { .. } = e {
            assert!(msg.contains("valid range is"), "{msg}");
        }
    }
}

/// Regression: the monotonic-Fz property test once claimed smooth wheels under braking too,
/// and failed at random (proptest case in wheel_model.proptest-regressions): a smooth wheel of
/// r = 10 mm, b = 12.8 mm on kls1-bevameter (c = 1716 Pa, n = 1.26) at slip −0.24 has
/// Fz ≈ −1e-4 N at hs = r/120. The same wheel under driving slip +0.24 is pressed down.
#[test]
fn regression_braking_on_a_cohesive_soil_can_lift_a_small_wheel() {
    let m = smooth(
        0.01,
        0.012_792_693_280_383_202,
        preset("kls1-bevameter").unwrap(),
        1.625,
    );
    let hs = 0.01 * 0.5 / 60.0;
    assert!(m.forces(hs, -0.241_881_927_398_042_8, 0.0).fz_n < 0.0);
    assert!(m.forces(hs, 0.241_881_927_398_042_8, 0.0).fz_n > 0.0);
}

fn any_geometry() -> impl Strategy<Value = WheelGeometry> {
    (0.01f64..0.5, 0.01f64..0.5, 0u32..40, 0.0f64..0.03, 0.0005f64..0.01)
        .prop_map(|(r, b, n, h, t)| lugged(r, b, n, h, t))
}

/// Wheels for which the equivalent-stress grouser model (seed eq. 9) is meant: smooth, or
/// with enough grousers (8–40) for the averaged tip stress to stand for them, lugs no
/// taller than a third of the radius.
fn realistic_geometry() -> impl Strategy<Value = WheelGeometry> {
    (
        0.01f64..0.5,
        0.01f64..0.5,
        prop_oneof![Just(0u32), 8u32..40],
        0.0f64..0.34,
        0.0005f64..0.01,
    )
        .prop_map(|(r, b, n, hr, t)| lugged(r, b, n, hr * r, t))
}

fn any_soil() -> impl Strategy<Value = Soil> {
    prop::sample::select(PRESET_NAMES.to_vec()).prop_map(|n| preset(n).unwrap())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn forces_are_finite_over_the_valid_domain(
        g in any_geometry(), soil in any_soil(), frac in 0.0f64..=1.0, slip in -1.0f64..=1.0,
        beta in -1.5f64..1.5, grav in 1.0f64..12.0,
    ) {
        if let Ok(m) = WheelTerrain::new(g, soil, ContactParams::default(), grav) {
            let f = m.forces_checked(frac * g.outer_radius_m(), slip, beta).unwrap();
            for v in [f.fx_n, f.fy_n, f.fz_n, f.tx_nm, f.ty_nm, f.tz_nm, f.angles.entry, f.angles.max, f.angles.exit] {
                prop_assert!(v.is_finite());
            }
        }
    }

    #[test]
    fn equilibrium_never_panics_and_is_finite_when_it_succeeds(
        g in any_geometry(), soil in any_soil(), load in 0.1f64..500.0, slip in -1.0f64..=1.0,
        beta in -1.0f64..1.0,
    ) {
        if let Ok(m) = WheelTerrain::new(g, soil, ContactParams::default(), 1.625) {
            match m.equilibrium(load, slip, beta, None) {
                Ok(e) => {
                    prop_assert!((e.forces.fz_n - load).abs() <= LOAD_TOLERANCE * load);
                    prop_assert!(e.forces.sinkage_m > 0.0 && e.forces.sinkage_m <= g.outer_radius_m());
                    prop_assert!(e.dp_per_w().is_finite());
                }
                Err(PhysicsError::Buried { max_load_n, .. }) => prop_assert!(max_load_n < load),
                Err(other) => prop_assert!(false, "unexpected error {other}"),
            }
        }
    }

    #[test]
    /// Fz rises with sinkage under driving slip (0 to 1), smooth and lugged wheels. Under
    /// braking it need not: the cohesion drives a backward shear over the whole contact even
    /// where the normal stress is nearly zero, and its vertical part τ sin θ pulls the wheel
    /// up in front. For a lugged wheel whose rim has not yet touched (normal stress μ σt) and
    /// for a small smooth wheel on a cohesive soil with n > ½ (normal term ∝ hs^(n+½), shear
    /// term ∝ c hs) Fz dips, even below zero, at small sinkage
    /// (`regression_braking_on_a_cohesive_soil_can_lift_a_small_wheel`). The equilibrium
    /// solver brackets its root and does not rely on monotonicity.
    fn normal_force_rises_monotonically_with_sinkage(
        g in realistic_geometry(), soil in any_soil(), slip in -0.5f64..=1.0, beta in -0.5f64..0.5,
    ) {
        let slip = slip.abs();
        if let Ok(m) = WheelTerrain::new(g, soil, ContactParams::default(), 1.625) {
            let mut last = 0.0;
            for i in 1..=60 {
                let hs = g.outer_radius_m() * 0.5 * i as f64 / 60.0;
                let fz = m.forces(hs, slip, beta).fz_n;
                prop_assert!(fz > last, "Fz({hs}) = {fz} <= {last}");
                last = fz;
            }
        }
    }

    #[test]
    fn slip_ratio_stays_in_its_range(vx in -2.0f64..2.0, w in -20.0f64..20.0, r in 0.01f64..0.5) {
        let s = wheel::slip_ratio(vx, w, r);
        prop_assert!((-1.0..=1.0).contains(&s));
    }
}
