//! Slip ratio and slip angle from the wheel's kinematics (seed eqs. 10–11).

/// Slip ratio λ \[-\] from the longitudinal velocity of the wheel centre `vx_m_s` \[m/s\],
/// the spin rate `omega_rad_s` \[rad/s\] and the radius `radius_m` \[m\] (seed eq. 10):
///
/// - driving, rω > vx: λ = 1 − vx/(rω) ∈ (0, 1];
/// - braking, rω < vx: λ = rω/vx − 1 ∈ [−1, 0);
/// - a stationary wheel (vx = 0, ω = 0) has λ = 0, a spinning wheel that does not move has
///   λ = 1, and a wheel that slides without turning has λ = −1.
///
/// Reverse travel (vx < 0 and ω < 0) is mirrored. Where vx and ω have opposite signs the
/// rim slides against the direction of travel: λ = 1 if |rω| ≥ |vx|, else −1.
pub fn slip_ratio(vx_m_s: f64, omega_rad_s: f64, radius_m: f64) -> f64 {
    let rw = radius_m * omega_rad_s;
    if vx_m_s == 0.0 && rw == 0.0 {
        return 0.0;
    }
    if vx_m_s * rw < 0.0 {
        return if rw.abs() >= vx_m_s.abs() { 1.0 } else { -1.0 };
    }
    let (v, rw) = (vx_m_s.abs(), rw.abs());
    if rw > v {
        1.0 - v / rw
    } else if rw < v {
        rw / v - 1.0
    } else {
        0.0
    }
}

/// The ratio vx/(rω) of the wheel centre's speed to the rim speed \[-\] that the shear
/// displacement needs (Wong & Reece 1967), from the slip ratio of eq. 10: 1 − λ when
/// driving (λ ≥ 0) and 1/(1 + λ) when braking (λ < 0). A locked wheel (λ = −1) slides
/// without turning and would give an infinite ratio; it is capped at 1e12, which saturates
/// every shear stress.
#[inline]
pub fn velocity_ratio(slip: f64) -> f64 {
    if slip >= 0.0 {
        1.0 - slip
    } else {
        1.0 / (1.0 + slip).max(1e-12)
    }
}

/// Slip angle β = atan(vy/vx) \[rad\] (seed eq. 11), in (−π/2, π/2) for vx ≠ 0.
///
/// With vx = 0 the angle is ±π/2 for vy ≠ 0 (pure side slide) and 0 when the wheel is at
/// rest. For reverse travel (vx < 0) the angle is measured from the direction of travel.
pub fn slip_angle(vx_m_s: f64, vy_m_s: f64) -> f64 {
    if vx_m_s == 0.0 {
        return if vy_m_s == 0.0 {
            0.0
        } else {
            std::f64::consts::FRAC_PI_2.copysign(vy_m_s)
        };
    }
    (vy_m_s / vx_m_s.abs()).atan()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn driving_and_braking_follow_eq_10() {
        // r ω = 0.1 m/s, vx = 0.08 m/s -> λ = 0.2
        assert!((slip_ratio(0.08, 1.0, 0.1) - 0.2).abs() < 1e-15);
        // r ω = 0.08, vx = 0.1 -> λ = -0.2
        assert!((slip_ratio(0.1, 0.8, 0.1) + 0.2).abs() < 1e-15);
        assert_eq!(slip_ratio(0.1, 1.0, 0.1), 0.0);
    }

    #[test]
    fn limits_are_explicit() {
        assert_eq!(slip_ratio(0.0, 0.0, 0.1), 0.0);
        assert_eq!(slip_ratio(0.0, 2.0, 0.1), 1.0);
        assert_eq!(slip_ratio(0.1, 0.0, 0.1), -1.0);
        assert_eq!(slip_ratio(-0.08, -1.0, 0.1), slip_ratio(0.08, 1.0, 0.1));
        assert_eq!(slip_angle(0.0, 0.0), 0.0);
        assert_eq!(slip_angle(0.0, 1.0), std::f64::consts::FRAC_PI_2);
        assert!((slip_angle(1.0, 1.0) - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
        assert_eq!(slip_angle(1.0, -0.5), -slip_angle(1.0, 0.5));
    }
}
