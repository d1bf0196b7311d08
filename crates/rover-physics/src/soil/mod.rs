//! Soil: pressure–sinkage laws, shear laws and presets (docs/model.md §2, seed §2.2).
//!
//! A [`Soil`] is validated at construction and then used in hot loops without further
//! checks. Every pressure–sinkage law reduces, for a given contact width and gravity, to
//! σ = k · z^n with an effective modulus k; [`PressureSinkage::modulus`] computes k once per
//! wheel, so that the stress loop costs one `powf` per node.

mod presets;

pub use presets::{PRESET_NAMES, preset};

use crate::error::{PhysicsError, Range, Result, check, non_negative, positive};

/// A pressure–sinkage law (docs/model.md §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PressureSinkage {
    /// Bekker: σ = (kc/b + kφ) z^n.
    Bekker {
        /// Cohesive modulus kc \[N m^-(n+1)\]. May be negative (a least-squares artefact)
        /// as long as kc/b + kφ > 0 for the width at hand.
        kc: f64,
        /// Frictional modulus kφ \[N m^-(n+2)\].
        kphi: f64,
        /// Sinkage exponent n \[-\].
        n: f64,
    },
    /// Reece: σ = (c k'c + γ b k'φ) (z/b)^n, with γ = ρ g the unit weight.
    Reece {
        /// Dimensionless cohesive modulus k'c \[-\].
        kc_prime: f64,
        /// Dimensionless frictional modulus k'φ \[-\].
        kphi_prime: f64,
        /// Sinkage exponent n \[-\].
        n: f64,
    },
    /// Lumped: σ = keq z^n (seed eq. 5 with its fitted value).
    Lumped {
        /// Lumped modulus keq \[N m^-(n+2)\].
        keq: f64,
        /// Sinkage exponent n \[-\].
        n: f64,
    },
}

impl PressureSinkage {
    /// The sinkage exponent n \[-\].
    pub fn exponent(&self) -> f64 {
        match *self {
            PressureSinkage::Bekker { n, .. }
            | PressureSinkage::Reece { n, .. }
            | PressureSinkage::Lumped { n, .. } => n,
        }
    }

    /// Short name of the law: `bekker`, `reece` or `lumped`.
    pub fn name(&self) -> &'static str {
        match self {
            PressureSinkage::Bekker { .. } => "bekker",
            PressureSinkage::Reece { .. } => "reece",
            PressureSinkage::Lumped { .. } => "lumped",
        }
    }

    /// Effective modulus k such that σ = k z^n for a contact of width `width_m`, with the
    /// exponent `n`, which differs from the law's own exponent n0 where a slip-sinkage term
    /// is active (Ding et al. 2011, n = n0 + n1 λ).
    ///
    /// Ding et al. define the slip term in the Reece form, σ = k0 (z/b)^n, where it is
    /// dimensionless. The Bekker and lumped laws carry the same reference length, the
    /// contact width b: σ = k z^n0 (z/b)^(n − n0). So
    ///
    /// - Bekker: k = (kc/b + kφ) b^(n0 − n)
    /// - Reece: k = (c k'c + ρ g b k'φ) b^-n
    /// - Lumped: k = keq b^(n0 − n)
    ///
    /// and a fitted n1 means the same on every wheel, whatever the unit of length. At
    /// n = n0 the factor is exactly 1. `cohesion_pa` is c \[Pa\], `unit_weight_n_m3` is
    /// ρ g \[N m⁻³\].
    #[inline]
    pub fn modulus(&self, width_m: f64, n: f64, cohesion_pa: f64, unit_weight_n_m3: f64) -> f64 {
        let slip_term = |n0: f64| if n == n0 { 1.0 } else { width_m.powf(n0 - n) };
        match *self {
            PressureSinkage::Bekker { kc, kphi, n: n0 } => (kc / width_m + kphi) * slip_term(n0),
            PressureSinkage::Reece {
                kc_prime, kphi_prime, ..
            } => (cohesion_pa * kc_prime + unit_weight_n_m3 * width_m * kphi_prime) * width_m.powf(-n),
            PressureSinkage::Lumped { keq, n: n0 } => keq * slip_term(n0),
        }
    }

    /// Normal pressure σ \[Pa\] under a plate (or wheel) of width `width_m` at sinkage
    /// `sinkage_m` ≥ 0, with the law's own exponent. Zero at zero sinkage.
    pub fn pressure(&self, sinkage_m: f64, width_m: f64, cohesion_pa: f64, unit_weight_n_m3: f64) -> f64 {
        let n = self.exponent();
        self.modulus(width_m, n, cohesion_pa, unit_weight_n_m3) * sinkage_m.max(0.0).powf(n)
    }

    fn validate(&self) -> Result<()> {
        let n = self.exponent();
        check("sinkage_exponent", n, Range::Open(0.0, 3.0))?;
        match *self {
            PressureSinkage::Bekker { kc, kphi, .. } => {
                check("kc", kc, Range::Open(f64::NEG_INFINITY, f64::INFINITY))?;
                check("kphi", kphi, Range::Open(f64::NEG_INFINITY, f64::INFINITY))?;
            }
            PressureSinkage::Reece {
                kc_prime, kphi_prime, ..
            } => {
                non_negative("kc_prime", kc_prime)?;
                non_negative("kphi_prime", kphi_prime)?;
                if kc_prime == 0.0 && kphi_prime == 0.0 {
                    return Err(PhysicsError::Inconsistent {
                        field: "kc_prime, kphi_prime".into(),
                        reason: "both are zero, so the soil would carry no load".into(),
                    });
                }
            }
            PressureSinkage::Lumped { keq, .. } => {
                positive("keq", keq)?;
            }
        }
        Ok(())
    }
}

/// Mohr–Coulomb shear strength τmax = c + σ tan φ \[Pa\] (seed eq. 6).
#[inline]
pub fn mohr_coulomb(cohesion_pa: f64, tan_friction: f64, normal_stress_pa: f64) -> f64 {
    cohesion_pa + normal_stress_pa * tan_friction
}

/// Janosi–Hanamoto shear stress τ = τmax (1 − e^(−|j|/K)) sign(j) \[Pa\] (seed eq. 7).
///
/// The sign follows the shear displacement j, so that braking (j < 0) gives a negative
/// stress of bounded magnitude. (The literal form 1 − e^(−j/K) grows without bound for
/// j < 0.) `modulus_m` is K \[m\] > 0.
#[inline]
pub fn janosi_hanamoto(shear_strength_pa: f64, displacement_m: f64, modulus_m: f64) -> f64 {
    janosi_hanamoto_with_decay(shear_strength_pa, displacement_m, modulus_m).0
}

/// [`janosi_hanamoto`]'s τ \[Pa\] with its decay factor e = e^(−|j|/K) \[-\], from which
/// the rates follow: ∂τ/∂j = τmax e / K and ∂τ/∂τmax = sign(j) (1 − e).
#[inline]
pub fn janosi_hanamoto_with_decay(shear_strength_pa: f64, displacement_m: f64, modulus_m: f64) -> (f64, f64) {
    let decay = (-displacement_m.abs() / modulus_m).exp();
    let mag = shear_strength_pa * (1.0 - decay);
    (if displacement_m < 0.0 { -mag } else { mag }, decay)
}

/// The raw parameters of a soil, in SI units. Turn into a [`Soil`] with [`Soil::new`].
#[derive(Debug, Clone, PartialEq)]
pub struct SoilParams {
    /// Identifier, such as `kls1`.
    pub name: String,
    /// Where the numbers come from.
    pub source: String,
    /// The pressure–sinkage law.
    pub pressure_sinkage: PressureSinkage,
    /// Cohesion c \[Pa\].
    pub cohesion_pa: f64,
    /// Internal friction angle φ \[rad\].
    pub friction_angle_rad: f64,
    /// Janosi–Hanamoto shear deformation modulus along the wheel, Kx \[m\].
    pub shear_modulus_x_m: f64,
    /// Janosi–Hanamoto shear deformation modulus across the wheel, Ky \[m\].
    pub shear_modulus_y_m: f64,
    /// Bulk density ρ \[kg m⁻³\].
    pub bulk_density_kg_m3: f64,
    /// Gravity under which the soil's parameters were measured \[m s⁻²\] (9.81 for a
    /// laboratory on Earth); `None` where the parameters are meant for the gravity of use
    /// as they stand. See [`Soil::pressure_sinkage_at`] for what it scales.
    pub test_gravity_m_s2: Option<f64>,
}

/// A validated soil.
#[derive(Debug, Clone, PartialEq)]
pub struct Soil {
    p: SoilParams,
    tan_phi: f64,
}

impl Soil {
    /// Validate the parameters.
    ///
    /// Ranges: n ∈ (0, 3); keq > 0; k'c, k'φ ≥ 0; c ≥ 0 Pa; φ ∈ (0, 90°); Kx, Ky > 0 m;
    /// ρ > 0 kg m⁻³. A negative Bekker kc is accepted here and checked against the wheel
    /// width where the soil meets a wheel.
    pub fn new(p: SoilParams) -> Result<Soil> {
        p.pressure_sinkage.validate()?;
        non_negative("cohesion_pa", p.cohesion_pa)?;
        check(
            "friction_angle_rad",
            p.friction_angle_rad,
            Range::Open(0.0, std::f64::consts::FRAC_PI_2),
        )?;
        positive("shear_modulus_x_m", p.shear_modulus_x_m)?;
        positive("shear_modulus_y_m", p.shear_modulus_y_m)?;
        positive("bulk_density_kg_m3", p.bulk_density_kg_m3)?;
        if let Some(g) = p.test_gravity_m_s2 {
            positive("test_gravity_m_s2", g)?;
        }
        let tan_phi = p.friction_angle_rad.tan();
        Ok(Soil { p, tan_phi })
    }

    /// The parameters.
    pub fn params(&self) -> &SoilParams {
        &self.p
    }
    /// Identifier.
    pub fn name(&self) -> &str {
        &self.p.name
    }
    /// The pressure–sinkage law.
    pub fn pressure_sinkage(&self) -> &PressureSinkage {
        &self.p.pressure_sinkage
    }
    /// Cohesion c \[Pa\].
    pub fn cohesion_pa(&self) -> f64 {
        self.p.cohesion_pa
    }
    /// Friction angle φ \[rad\].
    pub fn friction_angle_rad(&self) -> f64 {
        self.p.friction_angle_rad
    }
    /// tan φ \[-\].
    pub fn tan_friction(&self) -> f64 {
        self.tan_phi
    }
    /// Kx \[m\].
    pub fn shear_modulus_x_m(&self) -> f64 {
        self.p.shear_modulus_x_m
    }
    /// Ky \[m\].
    pub fn shear_modulus_y_m(&self) -> f64 {
        self.p.shear_modulus_y_m
    }
    /// ρ \[kg m⁻³\].
    pub fn bulk_density_kg_m3(&self) -> f64 {
        self.p.bulk_density_kg_m3
    }

    /// Gravity of the soil's own tests \[m s⁻²\], where known.
    pub fn test_gravity_m_s2(&self) -> Option<f64> {
        self.p.test_gravity_m_s2
    }

    /// The pressure–sinkage law as it holds under gravity `gravity_m_s2`, for parameters
    /// measured under the soil's [test gravity](Self::test_gravity_m_s2).
    ///
    /// Reece's form separates a cohesive term c k'c from a frictional term γ b k'φ with the
    /// unit weight γ = ρ g explicit (Reece 1965); k'c and k'φ are dimensionless, so the
    /// law carries over to any gravity through γ, and is returned as it is. Bekker's kc/b and
    /// kφ are the same two terms in dimensional form, so the frictional modulus scales with
    /// the unit weight, kφ g/g_test, and kc stays (Wong, J. Terramechanics 49:49, 2012,
    /// on predicting lunar performance from tests on Earth). The lumped law σ = keq z^n
    /// does not say which part of keq is frictional and cannot be scaled: it is returned as
    /// measured, and holds only at its test gravity. Cohesion, friction angle and shear
    /// modulus are strength properties of the soil and do not depend on gravity. Without a
    /// test gravity the law is returned as it is.
    pub fn pressure_sinkage_at(&self, gravity_m_s2: f64) -> PressureSinkage {
        match (self.p.pressure_sinkage, self.p.test_gravity_m_s2) {
            (PressureSinkage::Bekker { kc, kphi, n }, Some(g_test)) if g_test != gravity_m_s2 => {
                PressureSinkage::Bekker {
                    kc,
                    kphi: kphi * gravity_m_s2 / g_test,
                    n,
                }
            }
            (law, _) => law,
        }
    }

    /// Whether the pressure–sinkage law can carry over from the soil's test gravity to
    /// `gravity_m_s2`: false only for a lumped law measured at another gravity (see
    /// [`pressure_sinkage_at`](Self::pressure_sinkage_at)).
    pub fn scales_to_gravity(&self, gravity_m_s2: f64) -> bool {
        !matches!(
            (self.p.pressure_sinkage, self.p.test_gravity_m_s2),
            (PressureSinkage::Lumped { .. }, Some(g)) if (g - gravity_m_s2).abs() > 1e-9 * g
        )
    }

    /// Shear strength τmax = c + σ tan φ \[Pa\] at normal stress σ \[Pa\].
    pub fn shear_strength(&self, normal_stress_pa: f64) -> f64 {
        mohr_coulomb(self.p.cohesion_pa, self.tan_phi, normal_stress_pa)
    }

    /// Effective pressure–sinkage modulus for width `width_m` and exponent `n` under
    /// gravity `gravity_m_s2`, checked to be positive (docs/model.md §2: a negative Bekker kc
    /// is refused where kc/b + kφ ≤ 0).
    /// The law is the one that holds at that gravity ([`pressure_sinkage_at`](Self::pressure_sinkage_at)).
    pub fn modulus_for_width(&self, width_m: f64, n: f64, gravity_m_s2: f64) -> Result<f64> {
        let k = self.pressure_sinkage_at(gravity_m_s2).modulus(
            width_m,
            n,
            self.p.cohesion_pa,
            self.p.bulk_density_kg_m3 * gravity_m_s2,
        );
        if k.is_finite() && k > 0.0 {
            Ok(k)
        } else {
            Err(PhysicsError::Inconsistent {
                field: "pressure_sinkage".into(),
                reason: format!(
                    "the {} law of soil '{}' gives a modulus of {k} (must be > 0) for a width of {width_m} m",
                    self.p.pressure_sinkage.name(),
                    self.p.name
                ),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kls1() -> Soil {
        preset("kls1").unwrap()
    }

    #[test]
    fn every_preset_is_valid_and_carries_a_source() {
        for name in PRESET_NAMES {
            let s = preset(name).unwrap_or_else(|| panic!("{name} is listed but not defined"));
            assert!(!s.params().source.is_empty(), "{name} has no source");
            assert_eq!(s.name(), *name);
        }
        assert!(preset("no-such-soil").is_none());
    }

    #[test]
    fn the_three_laws_agree_where_their_parameters_correspond() {
        // A Bekker soil with kc = 0 and a Reece soil with k'c = 0, k'φ chosen so that
        // γ b k'φ b^-n = kφ, and a lumped soil with keq = kφ, give the same pressure.
        let (b, z, n, c, gamma): (f64, f64, f64, f64, f64) = (0.1, 0.01, 0.8, 1000.0, 1600.0 * 9.81);
        let kphi = 8.0e5;
        let bek = PressureSinkage::Bekker { kc: 0.0, kphi, n };
        let lum = PressureSinkage::Lumped { keq: kphi, n };
        let reece = PressureSinkage::Reece {
            kc_prime: 0.0,
            kphi_prime: kphi * b.powf(n) / (gamma * b),
            n,
        };
        let p = bek.pressure(z, b, c, gamma);
        assert!((lum.pressure(z, b, c, gamma) - p).abs() < 1e-9 * p);
        assert!((reece.pressure(z, b, c, gamma) - p).abs() < 1e-9 * p);
    }

    #[test]
    fn pressure_rises_with_sinkage_and_is_zero_at_the_surface() {
        let s = kls1();
        let ps = s.pressure_sinkage();
        assert_eq!(ps.pressure(0.0, 0.1, 2000.0, 17000.0), 0.0);
        let mut last = 0.0;
        for i in 1..50 {
            let p = ps.pressure(i as f64 * 1e-3, 0.1, 2000.0, 17000.0);
            assert!(p > last);
            last = p;
        }
    }

    #[test]
    fn janosi_is_odd_bounded_and_zero_at_zero() {
        let t = 5000.0;
        assert_eq!(janosi_hanamoto(t, 0.0, 0.01), 0.0);
        for j in [1e-4, 1e-3, 0.01, 0.1, 10.0] {
            let a = janosi_hanamoto(t, j, 0.01);
            assert_eq!(janosi_hanamoto(t, -j, 0.01), -a);
            assert!(a > 0.0 && a <= t);
        }
    }

    #[test]
    fn invalid_soil_names_the_field() {
        let mut p = kls1().params().clone();
        p.friction_angle_rad = 2.0;
        let e = Soil::new(p).unwrap_err().to_string();
        assert!(e.contains("friction_angle_rad") && e.contains('2'), "{e}");
        let mut p = kls1().params().clone();
        p.pressure_sinkage = PressureSinkage::Lumped { keq: -1.0, n: 0.5 };
        assert!(Soil::new(p).unwrap_err().to_string().contains("keq"));
        let mut p = kls1().params().clone();
        p.shear_modulus_x_m = f64::NAN;
        assert!(Soil::new(p).unwrap_err().to_string().contains("shear_modulus_x_m"));
    }

    #[test]
    fn negative_kc_is_accepted_only_where_the_modulus_stays_positive() {
        let s = preset("kls1-bevameter").unwrap();
        // kc = -44.06e3, kφ = 3581.8e3: kc/b + kφ > 0 for b > 0.0123 m.
        assert!(s.modulus_for_width(0.10, 1.2594, 9.81).is_ok());
        let e = s.modulus_for_width(0.01, 1.2594, 9.81).unwrap_err().to_string();
        assert!(e.contains("0.01") && e.contains("bekker"), "{e}");
    }
}
