//! Wheel geometry: radius, width and grousers (docs/model.md §3, seed §3.1).

use crate::error::{PhysicsError, Result, non_negative, positive};

/// Grousers (lugs) on the rim.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Grousers {
    /// Number of grousers N around the rim \[-\].
    pub count: u32,
    /// Grouser height h above the rim \[m\].
    pub height_m: f64,
    /// Grouser thickness tg along the rim (lug width) \[m\].
    pub thickness_m: f64,
}

/// A validated wheel: rim radius r, width b and optional grousers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WheelGeometry {
    radius_m: f64,
    width_m: f64,
    grousers: Grousers,
    area_ratio: f64,
}

impl WheelGeometry {
    /// A smooth wheel. r > 0 m, b > 0 m.
    pub fn smooth(radius_m: f64, width_m: f64) -> Result<Self> {
        Self::new(radius_m, width_m, Grousers::default())
    }

    /// A wheel with grousers. r > 0, b > 0, h ≥ 0, tg ≥ 0 (metres), N ≥ 0.
    ///
    /// The grouser area ratio μ = N tg / (2π rs), with rs = r + h (seed eq. 9), is the
    /// fraction of the outer circumference covered by grouser tips. Where N tg exceeds the
    /// circumference, μ is clamped to 1 and a warning is logged (docs/model.md §3).
    pub fn new(radius_m: f64, width_m: f64, grousers: Grousers) -> Result<Self> {
        positive("radius_m", radius_m)?;
        positive("width_m", width_m)?;
        non_negative("grouser_height_m", grousers.height_m)?;
        non_negative("grouser_thickness_m", grousers.thickness_m)?;
        if grousers.count > 0 && grousers.height_m > 0.0 && grousers.thickness_m == 0.0 {
            return Err(PhysicsError::Inconsistent {
                field: "grouser_thickness_m".into(),
                reason: format!(
                    "{} grousers of height {} m need a thickness > 0 m",
                    grousers.count, grousers.height_m
                ),
            });
        }
        let rs = radius_m + grousers.height_m;
        let mut area_ratio = f64::from(grousers.count) * grousers.thickness_m / (2.0 * std::f64::consts::PI * rs);
        if area_ratio > 1.0 {
            tracing::warn!(
                area_ratio,
                "grouser area ratio N tg / (2 pi rs) exceeds 1: the grousers cover the whole rim; using 1"
            );
            area_ratio = 1.0;
        }
        Ok(WheelGeometry {
            radius_m,
            width_m,
            grousers,
            area_ratio,
        })
    }

    /// Rim radius r \[m\].
    pub fn radius_m(&self) -> f64 {
        self.radius_m
    }
    /// Width b \[m\].
    pub fn width_m(&self) -> f64 {
        self.width_m
    }
    /// The grousers as given.
    pub fn grousers(&self) -> Grousers {
        self.grousers
    }
    /// Whether the wheel has grousers that stand above the rim (N > 0 and h > 0).
    pub fn has_grousers(&self) -> bool {
        self.grousers.count > 0 && self.grousers.height_m > 0.0
    }
    /// Outer radius rs = r + h with grousers, r without \[m\].
    pub fn outer_radius_m(&self) -> f64 {
        if self.has_grousers() {
            self.radius_m + self.grousers.height_m
        } else {
            self.radius_m
        }
    }
    /// Grouser area ratio μ ∈ [0, 1] \[-\].
    pub fn area_ratio(&self) -> f64 {
        self.area_ratio
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn area_ratio_of_a_typical_lugged_wheel() {
        let g = WheelGeometry::new(
            0.1,
            0.1,
            Grousers {
                count: 20,
                height_m: 0.01,
                thickness_m: 0.005,
            },
        )
        .unwrap();
        let expected = 20.0 * 0.005 / (2.0 * std::f64::consts::PI * 0.11);
        assert!((g.area_ratio() - expected).abs() < 1e-15);
        assert_eq!(g.outer_radius_m(), 0.11);
    }

    #[test]
    fn zero_height_or_count_is_a_smooth_wheel() {
        let g = WheelGeometry::new(
            0.1,
            0.1,
            Grousers {
                count: 12,
                height_m: 0.0,
                thickness_m: 0.004,
            },
        )
        .unwrap();
        assert!(!g.has_grousers());
        assert_eq!(g.outer_radius_m(), 0.1);
    }

    #[test]
    fn invalid_geometry_names_the_field() {
        for (r, b, h, t, field) in [
            (0.0, 0.1, 0.0, 0.0, "radius_m"),
            (0.1, -1.0, 0.0, 0.0, "width_m"),
            (0.1, 0.1, -0.01, 0.0, "grouser_height_m"),
            (0.1, 0.1, 0.0, f64::NAN, "grouser_thickness_m"),
        ] {
            let e = WheelGeometry::new(
                r,
                b,
                Grousers {
                    count: 4,
                    height_m: h,
                    thickness_m: t,
                },
            )
            .unwrap_err()
            .to_string();
            assert!(e.contains(field), "{e}");
        }
    }
}
