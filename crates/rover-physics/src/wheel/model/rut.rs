//! Rut memory: a wheel that runs in the rut of a wheel before it, on soil that follows
//! Wong's unload–reload law below the rut's floor (multipass).

use super::{NodeRates, Sums, WheelForces, WheelTerrain, shear_sign_changes};
use crate::numeric::sin_cos_vers;
use crate::wheel::stress::{Angles, entry_angle, equivalent_stress, exit_angle, max_stress_angle, pressure};

/// Wong's repetitive-loading law (Wong, Theory of Ground Vehicles, 4th ed., 2008, §2.4.3;
/// Wong, J. Terramechanics 21(2):117, 1984): soil loaded to sinkage zu and pressure pu and
/// then unloaded or reloaded follows the line σ = pu − ku (zu − z) with the slope
/// ku = k0 + Au zu; beyond zu it is back on the virgin pressure–sinkage curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RepetitiveLoading {
    /// k0 \[N m⁻³\], ≥ 0.
    pub k0_n_m3: f64,
    /// Au \[N m⁻⁴\], ≥ 0 (with k0 + Au zu > 0).
    pub au_n_m4: f64,
}

impl Default for RepetitiveLoading {
    /// Wong's values for LETE sand (Theory of Ground Vehicles, §2.4.3): k0 = 0,
    /// Au = 503 000 kN m⁻⁴.
    fn default() -> Self {
        RepetitiveLoading {
            k0_n_m3: 0.0,
            au_n_m4: 5.03e8,
        }
    }
}

/// The rut a wheel leaves: the depth its deepest point reached below the original surface
/// and the pressure the soil there carried.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Rut {
    /// Depth zu below the original surface \[m\].
    pub depth_m: f64,
    /// Pressure pu the soil carried at that depth \[Pa\] (on the virgin curve).
    pub pressure_pa: f64,
}

/// A rut as one stress distribution meets it: the reload line from the rebounded floor to
/// (zu, pu), then the virgin curve.
#[derive(Debug, Clone, Copy)]
struct RutLocal {
    /// zu \[m\] (absolute depth, below the original surface).
    zu: f64,
    /// pu \[Pa\].
    pu: f64,
    /// Depth of the rebounded floor ze = max(0, zu − pu/ku) \[m\].
    ze: f64,
}

impl RutLocal {
    fn new(zu: f64, pu: f64, law: &RepetitiveLoading) -> RutLocal {
        if !(zu > 0.0 && pu > 0.0) {
            return RutLocal {
                zu: 0.0,
                pu: 0.0,
                ze: 0.0,
            };
        }
        let ku = law.k0_n_m3 + law.au_n_m4 * zu;
        // Where the line would rebound above the original surface (pu/ku > zu), the floor
        // is the original surface and the reload line its secant to (zu, pu): the soil does
        // not rise above where it was.
        let ze = if ku > 0.0 { (zu - pu / ku).max(0.0) } else { 0.0 };
        RutLocal { zu, pu, ze }
    }

    /// σ at absolute depth z \[m\] on this rut, with the virgin law σ = k zⁿ.
    #[inline]
    fn pressure(&self, k: f64, n: f64, z: f64) -> f64 {
        if z >= self.zu {
            pressure(k, z, n)
        } else if z > self.ze {
            self.pu * (z - self.ze) / (self.zu - self.ze)
        } else {
            0.0
        }
    }
}

impl WheelTerrain {
    /// The rut this wheel leaves with `forces` at slip λ: its deepest point, and the
    /// virgin pressure there, deepened to `previous` where the wheel ran in a deeper rut.
    pub fn rut_left(&self, forces: &WheelForces, slip: f64, previous: Option<&Rut>) -> Rut {
        let n = self.sinkage_exponent(slip);
        let k = self
            .law
            .modulus(self.geom.width_m(), n, self.soil.cohesion_pa(), self.unit_weight);
        let here = Rut {
            depth_m: forces.sinkage_m,
            pressure_pa: pressure(k, forces.sinkage_m, n),
        };
        match previous {
            Some(p) if p.depth_m > here.depth_m => *p,
            _ => here,
        }
    }

    /// Forces at absolute sinkage hs (the deepest point below the original surface), slip
    /// and slip angle, for a wheel running in `rut`: the soil below the rut floor follows
    /// Wong's unload–reload law of the contact's [`RepetitiveLoading`] down to the rut's
    /// depth, and the virgin curve below. The contact starts at the rebounded floor, so the
    /// entry angle is acos(1 − (hs − ze)/rs). Without rut memory in the contact
    /// parameters, or with `None`, this is [`forces`](Self::forces).
    ///
    /// On a lugged wheel the lug tips meet the rut left by the tips before them, the rim
    /// the rut floor between the lugs, a grouser height higher. The contact is cut at every
    /// angle where a stress changes its branch, and each piece is integrated by
    /// Gauss–Legendre like a braking contact.
    pub fn forces_in_rut(&self, sinkage_m: f64, slip: f64, slip_angle_rad: f64, rut: Option<&Rut>) -> WheelForces {
        let (Some(law), Some(rut)) = (self.contact.rut_memory, rut) else {
            return self.forces(sinkage_m, slip, slip_angle_rad);
        };
        let rs = self.geom.outer_radius_m();
        let b = self.geom.width_m();
        let n = self.sinkage_exponent(slip);
        let k = self.law.modulus(b, n, self.soil.cohesion_pa(), self.unit_weight);
        let (a0, a1, kappa) = (self.contact.a0, self.contact.a1, self.contact.rebound_ratio);
        let lugged = self.geom.has_grousers();
        let h = if lugged { self.geom.grousers().height_m } else { 0.0 };
        let tip_rut = RutLocal::new(rut.depth_m, rut.pressure_pa, &law);
        let rim_zu = rut.depth_m - h;
        let rim_rut = RutLocal::new(rim_zu, pressure(k, rim_zu, n), &law);
        let angles_of = |depth: f64, radius: f64| {
            let entry = entry_angle(depth, radius);
            Angles {
                entry,
                max: max_stress_angle(entry, slip, a0, a1),
                exit: exit_angle(depth, radius, kappa),
            }
        };
        let tip_depth = sinkage_m - tip_rut.ze;
        let mut out = WheelForces {
            sinkage_m,
            rim_sinkage_m: sinkage_m - h,
            ..WheelForces::default()
        };
        if tip_depth <= 0.0 {
            return out;
        }
        let tip = angles_of(tip_depth, rs);
        out.angles = tip;
        let r = self.geom.radius_m();
        let rim_depth = sinkage_m - h - rim_rut.ze;
        let rim = (lugged && rim_depth > 0.0).then(|| angles_of(rim_depth, r));
        // Breakpoints: the angles of each distribution, where its local depth reaches zu
        // (front region, and its image in the rear), and the shear reversals.
        let mut bp = [(0.0f64, false); 16];
        let mut nb = 0;
        let mut add = |t: f64, singular: bool, bp: &mut [(f64, bool); 16]| {
            if nb < bp.len() {
                bp[nb] = (t, singular);
                nb += 1;
            }
        };
        let mut cuts = |a: &Angles, radius: f64, depth: f64, local: &RutLocal, bp: &mut [(f64, bool); 16]| {
            add(a.exit, true, bp);
            add(a.max, false, bp);
            add(a.entry, true, bp);
            // Local depth from the contact's own entry: z = radius (cos θ − cos θf); the
            // branch changes where z + ze = zu.
            let dz = local.zu - local.ze;
            if dz > 0.0 && dz < depth {
                let th_u = (a.entry.cos() + dz / radius).clamp(-1.0, 1.0).acos();
                if th_u > a.max && th_u < a.entry {
                    add(th_u, false, bp);
                    if a.max > a.exit {
                        let rear = a.exit + (a.entry - th_u) * (a.max - a.exit) / (a.entry - a.max);
                        add(rear, false, bp);
                    }
                }
            }
        };
        cuts(&tip, rs, tip_depth, &tip_rut, &mut bp);
        if let Some(rim) = &rim {
            cuts(rim, r, rim_depth, &rim_rut, &mut bp);
        }
        if slip < 0.0 {
            for root in shear_sign_changes(tip.entry, tip.exit, slip).into_iter().flatten() {
                add(root, true, &mut bp);
            }
        }
        let bp = &mut bp[..nb];
        bp.sort_by(|x, y| x.0.total_cmp(&y.0));
        let tan_beta = slip_angle_rad.tan();
        let node = self.node_terms(tip.entry, sin_cos_vers(tip.entry), rs, slip, tan_beta);
        // σ of one distribution at θ: the front's local depth at θ, or at the rear's
        // equivalent angle θe (seed eq. 8), shifted to absolute depth.
        let stress = |th: f64, a: &Angles, vers_entry: f64, radius: f64, local: &RutLocal| -> f64 {
            if th > a.entry || th < a.exit {
                return 0.0;
            }
            let te = if th >= a.max {
                th
            } else {
                a.entry - (th - a.exit) * (a.entry - a.max) / (a.max - a.exit)
            };
            let z = radius * (vers_entry - sin_cos_vers(te).2);
            if z <= 0.0 {
                return 0.0;
            }
            local.pressure(k, n, z + local.ze)
        };
        let tip_vers = node.vers_entry;
        let rim_vers = rim.map_or(0.0, |a| sin_cos_vers(a.entry).2);
        let mu = self.geom.area_ratio();
        let mut s = Sums::default();
        for (th, trig, wq) in self.piece_nodes(bp) {
            let st = stress(th, &tip, tip_vers, rs, &tip_rut);
            let sigma = match &rim {
                Some(rim) => equivalent_stress(mu, st, stress(th, rim, rim_vers, r, &rim_rut)),
                None if lugged => mu * st,
                None => st,
            };
            node.add::<false>(&mut s, wq, th, trig, sigma, true, NodeRates::default());
        }
        s.scale_into(&mut out, rs, b, node.lateral, tan_beta);
        out
    }
}
