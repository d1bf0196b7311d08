//! Regression tests for defects of the wheel–terrain model against its physics: the
//! braking kinematics, the dimensions of the slip–sinkage term, the soil's test gravity and
//! the friction bound under combined slip. Each test failed before its fix.

use rover_physics::soil::{PressureSinkage, Soil, SoilParams, janosi_hanamoto, preset};
use rover_physics::wheel::stress::{
    Angles, entry_angle, equivalent_stress, max_stress_angle, normal_stress, shear_displacement_x, shear_displacement_y,
};
use rover_physics::wheel::{ContactParams, Grousers, ShearMode, WheelGeometry, WheelTerrain, slip_ratio};

/// Shear displacement from the kinematics alone: a rim point enters the soil at θf and
/// turns with the wheel, θ(t) = θf − ω t; the soil under it is sheared at the slip velocity
/// rω − vx cos θ along the rim and vy across it (Wong & Reece 1967; Wong, Theory of Ground
/// Vehicles, ch. 2). Integrated by the midpoint rule in 200 000 steps.
fn kinematic_displacement(theta: f64, entry: f64, r: f64, vx: f64, vy: f64, omega: f64) -> (f64, f64) {
    let steps = 200_000;
    let t_end = (entry - theta) / omega;
    let dt = t_end / steps as f64;
    let (mut jx, mut jy) = (0.0, 0.0);
    for i in 0..steps {
        let th = entry - omega * (i as f64 + 0.5) * dt;
        jx += (r * omega - vx * th.cos()) * dt;
        jy += vy * dt;
    }
    (jx, jy)
}

/// Defect: the shear displacement used (1 − λ) for both signs of slip. With λ defined by
/// the seed's eq. 10 the factor that multiplies the sine term is vx/(rω), which is 1 − λ
/// when driving and 1/(1 + λ) when braking. Both signs, against the kinematics.
#[test]
fn regression_braking_shear_displacement_follows_the_kinematics() {
    let r = 0.1;
    let beta: f64 = 0.3;
    for (vx, omega) in [(0.1, 0.8), (0.08, 1.0), (0.1, 0.5), (0.05, 1.0)] {
        let slip = slip_ratio(vx, omega, r);
        let vy = vx * beta.tan();
        for (theta, entry) in [(0.0, 0.4), (-0.2, 0.5), (0.3, 0.6)] {
            let (jx, jy) = kinematic_displacement(theta, entry, r, vx, vy, omega);
            let gx = shear_displacement_x(theta, entry, r, slip);
            let gy = shear_displacement_y(theta, entry, r, slip, beta.tan());
            assert!(
                (gx - jx).abs() < 1e-9,
                "slip {slip} θ {theta}: jx {gx} vs kinematics {jx}"
            );
            assert!(
                (gy - jy).abs() < 1e-9,
                "slip {slip} θ {theta}: jy {gy} vs kinematics {jy}"
            );
        }
    }
}

/// The braking fix reaches the forces: the model's drawbar pull and torque at λ = −0.2
/// agree with a brute-force integration whose shear displacement comes from the kinematics.
#[test]
fn regression_braking_forces_use_the_kinematic_displacement() {
    let (r, b) = (0.06, 0.10);
    let m = WheelTerrain::new(
        WheelGeometry::smooth(r, b).unwrap(),
        preset("kls1").unwrap(),
        ContactParams::default(),
        9.81,
    )
    .unwrap();
    let soil = m.soil().clone();
    for (hs, vx, omega) in [(0.003, 0.1, 0.8 / r * 0.1), (0.004, 0.1, 0.5 / r * 0.1)] {
        let slip = slip_ratio(vx, omega, r);
        assert!(slip < 0.0);
        let got = m.forces(hs, slip, 0.0);
        let a = m.contact_angles(hs, slip);
        let n = m.sinkage_exponent(slip);
        let k = soil
            .pressure_sinkage()
            .modulus(b, n, soil.cohesion_pa(), soil.bulk_density_kg_m3() * 9.81);
        let panels = 20_000;
        let d = (a.entry - a.exit) / panels as f64;
        let (mut fx, mut fz, mut ty) = (0.0, 0.0, 0.0);
        for i in 0..panels {
            let th = a.exit + (i as f64 + 0.5) * d;
            let sigma = normal_stress(th, &a, r, k, n);
            // Closed form of the kinematic integral: r(θf − θ) − (vx/ω)(sin θf − sin θ).
            let jx = r * (a.entry - th) - vx / omega * (a.entry.sin() - th.sin());
            let tau = janosi_hanamoto(soil.shear_strength(sigma), jx, soil.shear_modulus_x_m());
            fx += d * (tau * th.cos() - sigma * th.sin());
            fz += d * (tau * th.sin() + sigma * th.cos());
            ty += d * tau;
        }
        let (fx, fz, ty) = (r * b * fx, r * b * fz, r * r * b * ty);
        assert!(
            (got.fx_n - fx).abs() < 1e-4 * fz,
            "slip {slip}: Fx {} vs {fx}",
            got.fx_n
        );
        assert!(
            (got.fz_n - fz).abs() < 1e-4 * fz,
            "slip {slip}: Fz {} vs {fz}",
            got.fz_n
        );
        assert!(
            (got.ty_nm - ty).abs() < 1e-4 * r * fz,
            "slip {slip}: Ty {} vs {ty}",
            got.ty_nm
        );
    }
}

/// Defect: n = n0 + n1 λ was applied to k z^n with z in metres, so the slip term depended
/// on the unit of length. In the Reece form of Ding et al. 2011, σ = k0 (z/b)^n, the slip
/// term is (z/b)^(n1 λ), dimensionless. A lumped soil and a Reece soil that give the same
/// pressure at λ = 0 for a width b must then agree at every slip.
#[test]
fn regression_slip_sinkage_is_dimensionless() {
    let b: f64 = 0.10;
    let n0: f64 = 0.8;
    let kls1 = preset("kls1").unwrap().params().clone();
    let gamma = kls1.bulk_density_kg_m3 * 9.81;
    let kphi_prime = 20.0;
    let reece = Soil::new(SoilParams {
        pressure_sinkage: PressureSinkage::Reece {
            kc_prime: 0.0,
            kphi_prime,
            n: n0,
        },
        ..kls1.clone()
    })
    .unwrap();
    let lumped = Soil::new(SoilParams {
        pressure_sinkage: PressureSinkage::Lumped {
            keq: gamma * b * kphi_prime * b.powf(-n0),
            n: n0,
        },
        ..kls1
    })
    .unwrap();
    let contact = ContactParams {
        slip_sinkage_n1: 0.3,
        ..ContactParams::default()
    };
    let g = WheelGeometry::smooth(0.06, b).unwrap();
    let mr = WheelTerrain::new(g, reece, contact, 9.81).unwrap();
    let ml = WheelTerrain::new(g, lumped, contact, 9.81).unwrap();
    for slip in [0.0, 0.3, 0.7, -0.4] {
        let (fr, fl) = (mr.forces(0.004, slip, 0.0), ml.forces(0.004, slip, 0.0));
        assert!(
            (fr.fz_n - fl.fz_n).abs() < 1e-9 * fr.fz_n,
            "slip {slip}: Reece Fz {} vs lumped {}",
            fr.fz_n,
            fl.fz_n
        );
    }
}

/// Defect: the independent shear law lets |(τx, τy)| reach √2 τmax, beyond Mohr–Coulomb:
/// |F|/W reached 1.02 at λ 0.5, β 60°. With the default contact parameters, the shear force
/// on the rim, (Ty/rs, Fy) without bulldozing, is bounded by the integral of the shear
/// strength, rs b ∫ (c + σ tan φ) dθ, at every slip and slip angle.
#[test]
fn regression_shear_respects_the_friction_bound_at_large_slip_angles() {
    let contact = ContactParams {
        bulldozing: false,
        ..ContactParams::default()
    };
    for soil in ["kls1", "dry-sand", "lunar-nominal"] {
        for geom in [
            WheelGeometry::smooth(0.06, 0.10).unwrap(),
            WheelGeometry::new(
                0.09,
                0.11,
                Grousers {
                    count: 24,
                    height_m: 0.01,
                    thickness_m: 0.004,
                },
            )
            .unwrap(),
        ] {
            let m = WheelTerrain::new(geom, preset(soil).unwrap(), contact, 9.81).unwrap();
            let s = m.soil().clone();
            let (rs, b) = (geom.outer_radius_m(), geom.width_m());
            for hs in [0.004, 0.012] {
                for slip in [0.1, 0.5, 0.9, -0.3] {
                    for beta_deg in [10.0f64, 30.0, 60.0, 80.0] {
                        let f = m.forces(hs, slip, beta_deg.to_radians());
                        // The shear strength integrated over the contact with the model's
                        // equivalent stress σe = μ σt + (1 − μ) σc (seed eq. 9).
                        let a = m.contact_angles(hs, slip);
                        let n = m.sinkage_exponent(slip);
                        let k = s
                            .pressure_sinkage()
                            .modulus(b, n, s.cohesion_pa(), s.bulk_density_kg_m3() * 9.81);
                        let (r, h, mu) = (geom.radius_m(), geom.grousers().height_m, geom.area_ratio());
                        let rim = (geom.has_grousers() && hs > h).then(|| {
                            let entry = entry_angle(hs - h, r);
                            Angles {
                                entry,
                                max: max_stress_angle(entry, slip, contact.a0, contact.a1),
                                exit: 0.0,
                            }
                        });
                        let panels = 4000;
                        let d = (a.entry - a.exit) / panels as f64;
                        let mut strength = 0.0;
                        for i in 0..panels {
                            let th = a.exit + (i as f64 + 0.5) * d;
                            let st = normal_stress(th, &a, rs, k, n);
                            let sigma = match (geom.has_grousers(), rim) {
                                (false, _) => st,
                                (true, None) => mu * st,
                                (true, Some(rim)) => equivalent_stress(mu, st, normal_stress(th, &rim, r, k, n)),
                            };
                            strength += d * s.shear_strength(sigma);
                        }
                        let bound = rs * b * strength;
                        let shear = (f.ty_nm / rs).hypot(f.fy_n);
                        assert!(
                            shear <= bound * (1.0 + 1e-3),
                            "{soil} {geom:?} hs {hs} slip {slip} β {beta_deg}°: |F| {shear} > bound {bound}"
                        );
                    }
                }
            }
        }
    }
    // The bound holds because the resultant law is the default.
    assert_eq!(ContactParams::default().shear, ShearMode::Resultant);
}

/// Defect: soils measured at 1 g were used at 1.625 m/s² unchanged. With n = 1, Bekker's law
/// is Reece's with kc = c k'c and kφ = γ k'φ (γ = ρ g of the test); Reece carries γ
/// explicitly, so a Bekker soil with a test gravity must give the Reece soil's forces at any
/// gravity of use, its kφ scaled by g/g_test. The lumped law cannot be scaled and says so.
#[test]
fn regression_soil_test_gravity_scales_the_frictional_modulus() {
    let base = preset("lunar-nominal").unwrap().params().clone();
    let (rho, c, g_test) = (base.bulk_density_kg_m3, base.cohesion_pa, 9.81);
    let (kc, kphi) = (1400.0, 820e3);
    let bekker = Soil::new(SoilParams {
        pressure_sinkage: PressureSinkage::Bekker { kc, kphi, n: 1.0 },
        test_gravity_m_s2: Some(g_test),
        ..base.clone()
    })
    .unwrap();
    let reece = Soil::new(SoilParams {
        pressure_sinkage: PressureSinkage::Reece {
            kc_prime: kc / c,
            kphi_prime: kphi / (rho * g_test),
            n: 1.0,
        },
        test_gravity_m_s2: Some(g_test),
        ..base
    })
    .unwrap();
    let g = WheelGeometry::smooth(0.1, 0.1).unwrap();
    for gravity in [9.81, 3.71, 1.625] {
        let mb = WheelTerrain::new(g, bekker.clone(), ContactParams::default(), gravity).unwrap();
        let mr = WheelTerrain::new(g, reece.clone(), ContactParams::default(), gravity).unwrap();
        let (eb, er) = (
            mb.equilibrium(40.0, 0.3, 0.0, None).unwrap(),
            mr.equilibrium(40.0, 0.3, 0.0, None).unwrap(),
        );
        assert!(
            (eb.forces.sinkage_m - er.forces.sinkage_m).abs() < 1e-6 * er.forces.sinkage_m,
            "g {gravity}: Bekker sinkage {} vs Reece {}",
            eb.forces.sinkage_m,
            er.forces.sinkage_m
        );
    }
    // Lower gravity, softer frictional term: the same load sinks deeper on the Moon.
    let h = |gravity| {
        WheelTerrain::new(g, bekker.clone(), ContactParams::default(), gravity)
            .unwrap()
            .equilibrium(40.0, 0.3, 0.0, None)
            .unwrap()
            .forces
            .sinkage_m
    };
    assert!(h(1.625) > 2.0 * h(9.81));
    let kls1 = preset("kls1").unwrap();
    assert!(kls1.scales_to_gravity(9.81) && !kls1.scales_to_gravity(1.625));
}

/// Rut memory (Wong's repetitive loading): off by default, and where it is on but no rut is
/// given, the forces are the virgin soil's. A rear wheel in the rut of an identical front
/// wheel, with a stiff reload line (little rebound), sinks further, but by less than the
/// first pass did (Wong, Theory of Ground Vehicles, §2.4.3: the sinkage grows with each
/// pass by shrinking increments). Its contact arc starts at the rut floor, so it shears a
/// shorter arc and needs less torque at the same slip and load.
#[test]
fn rut_memory_reloads_the_rut_of_the_wheel_before() {
    use rover_physics::wheel::{RepetitiveLoading, Rut};
    let g = WheelGeometry::smooth(0.06, 0.10).unwrap();
    assert!(ContactParams::default().rut_memory.is_none());
    let plain = WheelTerrain::new(g, preset("kls1").unwrap(), ContactParams::default(), 9.81).unwrap();
    let rut = Rut {
        depth_m: 0.003,
        pressure_pa: 5e4,
    };
    // Without rut memory a rut changes nothing.
    assert_eq!(
        plain.forces_in_rut(0.003, 0.3, 0.0, Some(&rut)),
        plain.forces(0.003, 0.3, 0.0)
    );
    let stiff = ContactParams {
        rut_memory: Some(RepetitiveLoading {
            k0_n_m3: 0.0,
            au_n_m4: 1e12,
        }),
        ..ContactParams::default()
    };
    let m = WheelTerrain::new(g, preset("kls1").unwrap(), stiff, 9.81).unwrap();
    assert_eq!(m.forces_in_rut(0.003, 0.3, 0.0, None), m.forces(0.003, 0.3, 0.0));
    // A rut of zero depth is virgin soil: the rut path's quadrature agrees with the plain one.
    let flat = Rut::default();
    let (a, b) = (m.forces_in_rut(0.003, 0.3, 0.0, Some(&flat)), m.forces(0.003, 0.3, 0.0));
    assert!((a.fz_n - b.fz_n).abs() < 1e-3 * b.fz_n && (a.fx_n - b.fx_n).abs() < 1e-3 * b.fz_n);
    for slip in [0.2, 0.5] {
        let front = m.equilibrium(48.0, slip, 0.0, None).unwrap();
        let rut = m.rut_left(&front.forces, slip, None);
        assert_eq!(rut.depth_m, front.forces.sinkage_m);
        let rear = m.equilibrium_in_rut(48.0, slip, 0.0, None, Some(&rut)).unwrap();
        assert!((rear.forces.fz_n - 48.0).abs() < 1e-6 * 48.0);
        let (hf, hr) = (front.forces.sinkage_m, rear.forces.sinkage_m);
        assert!(hr > hf && hr - hf < hf, "slip {slip}: rear sinkage {hr} vs front {hf}");
        assert!(rear.forces.angles.entry < front.forces.angles.entry);
        assert!(
            rear.forces.ty_nm < front.forces.ty_nm,
            "slip {slip}: rear torque {} vs front {}",
            rear.forces.ty_nm,
            front.forces.ty_nm
        );
    }
    // Wong's LETE-sand line at these millimetre ruts rebounds fully (pu/ku > zu): still a
    // solution, and finite.
    let lete = ContactParams {
        rut_memory: Some(RepetitiveLoading::default()),
        ..ContactParams::default()
    };
    let m = WheelTerrain::new(g, preset("kls1").unwrap(), lete, 9.81).unwrap();
    let front = m.equilibrium(48.0, 0.3, 0.0, None).unwrap();
    let rut = m.rut_left(&front.forces, 0.3, None);
    let rear = m.equilibrium_in_rut(48.0, 0.3, 0.0, None, Some(&rut)).unwrap();
    assert!(rear.forces.fx_n.is_finite() && rear.forces.sinkage_m > 0.0);
}

/// The rim and tip sinkage of a lugged wheel differ by the lug height; on a smooth wheel
/// they are the same.
#[test]
fn rim_sinkage_is_the_tip_sinkage_less_the_lug_height() {
    let lugged = WheelGeometry::new(
        0.09,
        0.11,
        Grousers {
            count: 24,
            height_m: 0.01,
            thickness_m: 0.004,
        },
    )
    .unwrap();
    let m = WheelTerrain::new(lugged, preset("kls1").unwrap(), ContactParams::default(), 9.81).unwrap();
    let f = m.equilibrium(80.0, 0.3, 0.0, None).unwrap().forces;
    assert!((f.sinkage_m - f.rim_sinkage_m - 0.01).abs() < 1e-15);
    let s = WheelTerrain::new(
        WheelGeometry::smooth(0.09, 0.11).unwrap(),
        preset("kls1").unwrap(),
        ContactParams::default(),
        9.81,
    )
    .unwrap();
    let f = s.forces(0.004, 0.3, 0.0);
    assert_eq!(f.sinkage_m, f.rim_sinkage_m);
}

/// The wheel–soil interface bounds the shear on a smooth rim: at high slip the torque over
/// radius and load approaches ca A/W + tan δ rather than the soil's tan φ (Yong et al.
/// 1984), and without an interface nothing changes.
#[test]
fn interface_friction_bounds_the_rim_shear() {
    use rover_physics::wheel::Interface;
    let g = WheelGeometry::smooth(0.06, 0.10).unwrap();
    let soil = preset("kls1").unwrap();
    let base = WheelTerrain::new(g, soil.clone(), ContactParams::default(), 9.81).unwrap();
    let delta = 20f64.to_radians();
    let m = WheelTerrain::new(
        g,
        soil,
        ContactParams {
            interface: Some(Interface {
                friction_angle_rad: delta,
                adhesion_pa: 0.0,
            }),
            ..ContactParams::default()
        },
        9.81,
    )
    .unwrap();
    let eb = base.equilibrium(48.0, 0.9, 0.0, None).unwrap();
    let e = m.equilibrium(48.0, 0.9, 0.0, None).unwrap();
    let ratio = |e: &rover_physics::wheel::Equilibrium| e.forces.ty_nm / (0.06 * 48.0);
    assert!(ratio(&e) < ratio(&eb), "{} vs {}", ratio(&e), ratio(&eb));
    // Shear at most σ tan δ everywhere, so Ty/rs ≤ tan δ ∫σ rs b dθ ≤ tan δ W / cos θf.
    let bound = delta.tan() / e.forces.angles.entry.cos() * 1.001;
    assert!(ratio(&e) <= bound, "{} vs {bound}", ratio(&e));
}

/// Ding's lug model: with λs = 1 the equivalent surface is the lug tips and nothing
/// protrudes, so the wheel is the smooth wheel of radius r + h; with λs < 1 the lug faces
/// beyond re add thrust at driving slip (more pull than the equivalent smooth wheel alone at
/// the same equivalent sinkage), and the rim sinkage is the tip sinkage less h.
#[test]
fn ding_lug_model_reduces_to_the_equivalent_smooth_wheel_and_adds_lug_thrust() {
    use rover_physics::wheel::LugModel;
    let (r, b, h) = (0.15, 0.16, 0.01);
    let lugged = WheelGeometry::new(
        r,
        b,
        Grousers {
            count: 30,
            height_m: h,
            thickness_m: 0.002,
        },
    )
    .unwrap();
    let soil = preset("dry-sand").unwrap();
    let with = |ratio: f64| {
        WheelTerrain::new(
            lugged,
            soil.clone(),
            ContactParams {
                lugs: LugModel::EquivalentRadius { height_ratio: ratio },
                ..ContactParams::default()
            },
            9.81,
        )
        .unwrap()
    };
    let smooth = |radius: f64| {
        WheelTerrain::new(
            WheelGeometry::smooth(radius, b).unwrap(),
            soil.clone(),
            ContactParams::default(),
            9.81,
        )
        .unwrap()
    };
    let (a, e) = (with(1.0).forces(0.012, 0.3, 0.0), smooth(r + h).forces(0.012, 0.3, 0.0));
    assert_eq!((a.fx_n, a.fz_n, a.ty_nm), (e.fx_n, e.fz_n, e.ty_nm));
    let half = with(0.5).forces(0.012, 0.3, 0.0);
    let eq = smooth(r + 0.5 * h).forces(0.012 - 0.5 * h, 0.3, 0.0);
    assert!(half.fx_n > eq.fx_n && half.ty_nm > eq.ty_nm, "{half:?} vs {eq:?}");
    assert!((half.rim_sinkage_m - (0.012 - h)).abs() < 1e-15);
    assert!(
        WheelTerrain::new(
            lugged,
            soil,
            ContactParams {
                lugs: LugModel::EquivalentRadius { height_ratio: 1.5 },
                ..ContactParams::default()
            },
            9.81
        )
        .unwrap_err()
        .to_string()
        .contains("lug_height_ratio")
    );
}
