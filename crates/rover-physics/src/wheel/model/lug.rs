//! Lugs (grousers) in Ding et al.'s model (J. Terramechanics 48:27, 2011): the soil trapped
//! between the lugs moves with the wheel, a smooth wheel of the equivalent radius, and the
//! lug faces beyond it add the thrust of the soil's passive resistance. The seed's own lug
//! model, the equivalent stress of eq. 9, is part of the force evaluation in `model.rs`.

use super::{ContactParams, WheelForces, WheelTerrain};
use crate::error::Result;
use crate::numeric::sin_cos_vers;
use crate::soil::{Soil, janosi_hanamoto};
use crate::wheel::geometry::WheelGeometry;
use crate::wheel::stress::entry_angle;

/// How the lugs (grousers) of a wheel act on the soil.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum LugModel {
    /// The seed's eq. 9: the lug tips carry μ of the soil's pressure on the outer radius,
    /// the rim between them 1 − μ once it touches; shear on the outer radius.
    #[default]
    EquivalentStress,
    /// After Ding et al. (J. Terramechanics 48:27, 2011): the soil trapped between the lugs
    /// moves with the wheel, which acts as a smooth wheel of the equivalent radius
    /// re = r + λs h (`height_ratio` λs ∈ [0, 1]); the part of each lug face beyond re
    /// adds the thrust of the soil's passive resistance, mobilised with the shear
    /// displacement (see [`WheelTerrain::forces`]).
    EquivalentRadius {
        /// λs ∈ [0, 1]: where between the rim (0) and the lug tips (1) the equivalent
        /// surface lies.
        height_ratio: f64,
    },
}

/// A lugged wheel in Ding's model: a smooth wheel of radius re = r + λs h, and lug faces of
/// height (1 − λs) h beyond it.
#[derive(Debug, Clone)]
pub(super) struct LugEquivalent {
    smooth: WheelTerrain,
    /// (1 − λs) h \[m\].
    protrusion_m: f64,
    /// Lugs per radian, N/(2π).
    per_radian: f64,
    /// Rankine's passive coefficient Kp = tan²(45° + φ/2) and its root.
    kp: f64,
    sqrt_kp: f64,
}

impl LugEquivalent {
    /// Ding's model of a lugged wheel under `contact`, or `None` where the contact asks for
    /// the seed's equivalent stress or the wheel is smooth.
    pub(super) fn new(
        geom: &WheelGeometry,
        soil: &Soil,
        contact: &ContactParams,
        gravity_m_s2: f64,
    ) -> Result<Option<LugEquivalent>> {
        Ok(match contact.lugs {
            LugModel::EquivalentRadius { height_ratio } if geom.has_grousers() => {
                let gr = geom.grousers();
                let smooth_geom = WheelGeometry::smooth(geom.radius_m() + height_ratio * gr.height_m, geom.width_m())?;
                let smooth = WheelTerrain::new(
                    smooth_geom,
                    soil.clone(),
                    ContactParams {
                        lugs: LugModel::EquivalentStress,
                        ..*contact
                    },
                    gravity_m_s2,
                )?;
                let kp = (std::f64::consts::FRAC_PI_4 + 0.5 * soil.friction_angle_rad())
                    .tan()
                    .powi(2);
                Some(LugEquivalent {
                    smooth,
                    protrusion_m: (1.0 - height_ratio) * gr.height_m,
                    per_radian: f64::from(gr.count) / (2.0 * std::f64::consts::PI),
                    kp,
                    sqrt_kp: kp.sqrt(),
                })
            }
            _ => None,
        })
    }
}

impl WheelTerrain {
    /// Ding's lug model at tip sinkage hs: the smooth wheel of radius re at sinkage
    /// hs − (1 − λs) h, plus the thrust of the lug faces beyond re. A lug at rim angle θ
    /// whose tip is zt = rs (cos θ − cos θft) below the surface presses a face of height
    /// p = min((1 − λs) h, zt) against the soil, which resists with Rankine's passive
    /// pressure γ z Kp + 2 c √Kp over the depths zt − p to zt (Bekker, *Theory of Land
    /// Locomotion*, 1956, on grouser thrust; Wong, *Theory of Ground Vehicles*, §1.3):
    /// F = b [γ Kp (zt² − (zt − p)²)/2 + 2 c √Kp p], mobilised as the shear is,
    /// (1 − e^(−|j|/K)) sgn j with the displacement j of the lug tip. Spread over the N/(2π)
    /// lugs per radian of the contact (an average over the wheel's turn), it acts along the
    /// rim like a shear force: Fx += F cos θ, Fz += F sin θ, Ty += F (rs − p/2).
    pub(super) fn lug_equivalent_forces(
        &self,
        eq: &LugEquivalent,
        sinkage_m: f64,
        slip: f64,
        slip_angle_rad: f64,
    ) -> WheelForces {
        let h = self.geom.grousers().height_m;
        let rs = self.geom.outer_radius_m();
        let re = eq.smooth.geometry().radius_m();
        let he = (sinkage_m - eq.protrusion_m).clamp(0.0, re);
        let mut out = if he > 0.0 {
            eq.smooth.forces(he, slip, slip_angle_rad)
        } else {
            WheelForces::default()
        };
        out.sinkage_m = sinkage_m;
        out.rim_sinkage_m = sinkage_m - h;
        let tip = entry_angle(sinkage_m, rs);
        if tip <= 0.0 {
            return out;
        }
        let exit = if he > 0.0 { out.angles.exit } else { 0.0 };
        let (sin_tip, _, vers_tip) = sin_cos_vers(tip);
        let q = super::super::slip::velocity_ratio(slip);
        let (c, k) = (self.soil.cohesion_pa(), self.soil.shear_modulus_x_m());
        let (mut fx, mut fz, mut ty) = (0.0, 0.0, 0.0);
        let len = tip - exit;
        for &(t, w) in &self.rule.maps[3] {
            let th = exit + len * t;
            let (sin_t, cos_t, vers_t) = sin_cos_vers(th);
            let zt = rs * (vers_tip - vers_t);
            if zt <= 0.0 {
                continue;
            }
            let p = eq.protrusion_m.min(zt);
            let face = self.unit_weight * eq.kp * (zt * zt - (zt - p) * (zt - p)) * 0.5 + 2.0 * c * eq.sqrt_kp * p;
            let j = rs * ((tip - th) - q * (sin_tip - sin_t));
            let f = janosi_hanamoto(face, j, k) * eq.per_radian * w * len;
            fx += f * cos_t;
            fz += f * sin_t;
            ty += f * (rs - 0.5 * p);
        }
        let b = self.geom.width_m();
        out.fx_n += b * fx;
        out.fz_n += b * fz;
        out.ty_nm += b * ty;
        out
    }
}
