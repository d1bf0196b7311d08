//! The pieces of the Wong–Reece wheel model as pure functions (docs/model.md §3, seed eqs. 8–21).
//!
//! Angles θ on the rim are measured from the downward vertical through the axle, positive
//! toward the direction of travel: the entry angle θf > 0 is at the front, the exit angle
//! θr ≤ 0 at the back.

use crate::numeric::sin_cos_vers;

/// Entry angle θf = acos(1 − hs/r) \[rad\] for sinkage hs ∈ [0, r] \[m\] of a rim of radius
/// r \[m\] (docs/model.md §3).
///
/// Computed as 2 asin(√(hs/2r)), the same angle without the rounding of 1 − hs/r, which
/// leaves only eight digits of θf at hs/r = 10⁻⁹ (a large wheel on firm soil).
#[inline]
pub fn entry_angle(sinkage_m: f64, radius_m: f64) -> f64 {
    2.0 * (0.5 * sinkage_m / radius_m).clamp(0.0, 1.0).sqrt().asin()
}

/// Exit angle θr = −acos(1 − κ hs/r) \[rad\] with rebound ratio κ ∈ [0, 1] (docs/model.md §3);
/// κ = 0 gives θr = 0, the seed's implicit choice. Computed as [`entry_angle`] is.
#[inline]
pub fn exit_angle(sinkage_m: f64, radius_m: f64, rebound_ratio: f64) -> f64 {
    // `0.0 - x` rather than `-x`: no negative zero in tables when κ = 0.
    0.0 - entry_angle(rebound_ratio * sinkage_m, radius_m)
}

/// Angle of maximum normal stress θm = (a0 + a1 λ) θf \[rad\] (Wong & Reece 1967; defaults
/// a0 = 0.4, a1 = 0.15 from Ishigami et al. 2007).
#[inline]
pub fn max_stress_angle(entry_angle_rad: f64, slip: f64, a0: f64, a1: f64) -> f64 {
    (a0 + a1 * slip) * entry_angle_rad
}

/// Local sinkage z(θ) = r (cos θ − cos θf) \[m\] of the rim point at angle θ, as
/// r (vers θf − vers θ) with the versine 1 − cos (see [`normal_stress_vers`]).
#[inline]
pub fn local_sinkage(theta_rad: f64, entry_angle_rad: f64, radius_m: f64) -> f64 {
    radius_m * (sin_cos_vers(entry_angle_rad).2 - sin_cos_vers(theta_rad).2)
}

/// Normal stress σ(θ) \[Pa\] on a rim of radius r (seed eq. 8, docs/model.md §3), for a
/// pressure–sinkage law σ = k z^n with modulus k \[N m^-(n+2)\]:
///
/// - front region θm ≤ θ ≤ θf: σ = k [r (cos θ − cos θf)]^n;
/// - rear region θr ≤ θ < θm: σ = k [r (cos θe − cos θf)]^n with the equivalent front
///   angle θe = θf − (θ − θr)(θf − θm)/(θm − θr).
///
/// The exponent applies to the whole difference: (cos θ − cos θf)^n, not
/// cos θ − (cos θf)^n. Zero outside [θr, θf].
#[inline]
pub fn normal_stress(theta_rad: f64, angles: &Angles, radius_m: f64, modulus: f64, n: f64) -> f64 {
    normal_stress_vers(
        theta_rad,
        sin_cos_vers(theta_rad).2,
        angles,
        sin_cos_vers(angles.entry).2,
        radius_m,
        modulus,
        n,
    )
}

/// [`normal_stress`] with the versines 1 − cos θ and 1 − cos θf already at hand (the
/// quadrature loop has them, [`sin_cos_vers`]): the local sinkage is
/// r (vers θf − vers θ), which keeps its precision where cos θ − cos θf would cancel.
#[inline(always)]
pub fn normal_stress_vers(
    theta_rad: f64,
    vers_theta: f64,
    angles: &Angles,
    vers_entry: f64,
    radius_m: f64,
    modulus: f64,
    n: f64,
) -> f64 {
    let Angles { entry, max, exit } = *angles;
    if theta_rad > entry || theta_rad < exit {
        return 0.0;
    }
    let vers_e = if theta_rad >= max {
        vers_theta
    } else {
        sin_cos_vers(entry - (theta_rad - exit) * (entry - max) / (max - exit)).2
    };
    pressure(modulus, radius_m * (vers_entry - vers_e), n)
}

/// The pressure–sinkage law σ = k z^n \[Pa\] at local sinkage z \[m\]; zero for z ≤ 0.
///
/// Computed as k exp(n ln z), which agrees with `powf` to a few ulp for the exponents of
/// soils (0 < n < 3) and costs less.
#[inline(always)]
pub fn pressure(modulus: f64, z_m: f64, n: f64) -> f64 {
    if z_m <= 0.0 {
        0.0
    } else {
        modulus * (n * z_m.ln()).exp()
    }
}

/// Equivalent normal stress of a grouser wheel σe \[Pa\] (seed eq. 9):
/// σe = μ σt + (1 − μ) σc where the rim between the grousers touches the soil
/// (θr ≤ θ ≤ θfc), and σe = μ σt between θfc and θft. `rim_stress_pa` is σc, zero where the
/// rim does not touch.
#[inline]
pub fn equivalent_stress(area_ratio: f64, tip_stress_pa: f64, rim_stress_pa: f64) -> f64 {
    area_ratio * tip_stress_pa + (1.0 - area_ratio) * rim_stress_pa
}

/// Longitudinal shear displacement jx(θ) = r [(θf − θ) − (vx/(rω))(sin θf − sin θ)] \[m\]
/// (seed eq. 16), with vx/(rω) = 1 − λ when driving and 1/(1 + λ) when braking
/// ([`velocity_ratio`](super::slip::velocity_ratio)): the integral of the slip velocity
/// rω − vx cos θ over the time the rim point has spent in the soil. (The seed writes 1 − λ
/// for both signs, which holds for driving only.) Negative under braking, and the shear
/// stress with it.
#[inline]
pub fn shear_displacement_x(theta_rad: f64, entry_angle_rad: f64, radius_m: f64, slip: f64) -> f64 {
    let ratio = super::slip::velocity_ratio(slip);
    radius_m * ((entry_angle_rad - theta_rad) - ratio * (entry_angle_rad.sin() - theta_rad.sin()))
}

/// Lateral shear displacement jy(θ) = r (vx/(rω))(θf − θ) tan β \[m\] (seed eq. 17, with
/// the velocity ratio of [`shear_displacement_x`]): the lateral velocity vy = vx tan β over
/// the time (θf − θ)/ω in the soil.
#[inline]
pub fn shear_displacement_y(
    theta_rad: f64,
    entry_angle_rad: f64,
    radius_m: f64,
    slip: f64,
    tan_slip_angle: f64,
) -> f64 {
    radius_m * super::slip::velocity_ratio(slip) * (entry_angle_rad - theta_rad) * tan_slip_angle
}

/// Coefficients (D1, D2) of side-face bulldozing (Ishigami et al. 2007; seed eqs. 20–21)
/// for friction angle φ \[rad\], with the destructive angle Xc = π/4 − φ/2:
/// D1 = cot Xc + tan(Xc + φ), D2 = cot Xc + cot² Xc / cot φ.
pub fn bulldozing_coefficients(friction_angle_rad: f64) -> (f64, f64) {
    let xc = std::f64::consts::FRAC_PI_4 - 0.5 * friction_angle_rad;
    let cot_xc = 1.0 / xc.tan();
    let d1 = cot_xc + (xc + friction_angle_rad).tan();
    let d2 = cot_xc + cot_xc * cot_xc * friction_angle_rad.tan();
    (d1, d2)
}

/// Side-face bulldozing resistance per unit width Rb(z) = D1 (c z + ½ ρ g z² D2) \[N/m\]
/// (seed eq. 19 with the unit weight ρ g in place of the printed ρ, docs/model.md §3).
#[inline]
pub fn bulldozing_resistance(z_m: f64, cohesion_pa: f64, unit_weight_n_m3: f64, d1: f64, d2: f64) -> f64 {
    if z_m <= 0.0 {
        return 0.0;
    }
    d1 * (cohesion_pa * z_m + 0.5 * unit_weight_n_m3 * z_m * z_m * d2)
}

/// The three contact angles of one stress distribution \[rad\].
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Angles {
    /// Entry angle θf.
    pub entry: f64,
    /// Angle of maximum stress θm.
    pub max: f64,
    /// Exit angle θr.
    pub exit: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn regression_power_applies_to_the_whole_cosine_difference() {
        // Pins the (cos θ − cos θf)^n precedence: a public implementation computes
        // cos θ − (cos θf)^n instead.
        let a = Angles {
            entry: 0.6,
            max: 0.25,
            exit: 0.0,
        };
        let (r, k, n) = (0.1, 1.0e6, 0.5);
        let th: f64 = 0.3;
        let right = k * (r * (th.cos() - a.entry.cos())).powf(n);
        let wrong = k * (r * (th.cos() - a.entry.cos().powf(n)));
        let got = normal_stress(th, &a, r, k, n);
        assert!((got - right).abs() < 1e-9 * right, "{got} vs {right}");
        assert!((got - wrong).abs() > 0.1 * right);
    }

    #[test]
    fn stress_is_zero_at_entry_and_exit_and_peaks_at_theta_m() {
        let a = Angles {
            entry: 0.5,
            max: 0.2,
            exit: -0.05,
        };
        let s = |t| normal_stress(t, &a, 0.1, 1e6, 0.8);
        assert_eq!(s(0.5), 0.0);
        assert!(s(-0.05).abs() < 1e-6);
        let peak = s(0.2);
        for i in 0..=100 {
            let t = -0.05 + 0.55 * i as f64 / 100.0;
            assert!(s(t) <= peak * (1.0 + 1e-12));
        }
        assert_eq!(s(0.6), 0.0);
        assert_eq!(s(-0.1), 0.0);
    }

    #[test]
    fn entry_angle_limits() {
        assert_eq!(entry_angle(0.0, 0.1), 0.0);
        assert!((entry_angle(0.1, 0.1) - FRAC_PI_2).abs() < 1e-15);
        assert_eq!(exit_angle(0.05, 0.1, 0.0), 0.0);
        assert!(exit_angle(0.05, 0.1, 0.5) < 0.0);
    }

    #[test]
    fn bulldozing_coefficients_by_hand() {
        // φ = 30°: Xc = 30°, cot Xc = √3, tan 60° = √3 -> D1 = 2√3;
        // D2 = √3 + 3 · tan 30° = √3 + √3 = 2√3.
        let (d1, d2) = bulldozing_coefficients(30f64.to_radians());
        let s3 = 3f64.sqrt();
        assert!((d1 - 2.0 * s3).abs() < 1e-12, "{d1}");
        assert!((d2 - 2.0 * s3).abs() < 1e-12, "{d2}");
    }

    #[test]
    fn shear_displacement_signs() {
        // Driving slip: positive; braking: negative over the front of the contact.
        assert!(shear_displacement_x(0.0, 0.4, 0.1, 0.5) > 0.0);
        assert!(shear_displacement_x(0.0, 0.4, 0.1, -0.5) < 0.0);
        assert_eq!(shear_displacement_x(0.4, 0.4, 0.1, 0.5), 0.0);
        assert_eq!(shear_displacement_y(0.1, 0.4, 0.1, 0.2, 0.0), 0.0);
    }
}
