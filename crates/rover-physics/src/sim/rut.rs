//! Rut memory in the simulator (docs/dynamics.md, "Multipass"): with
//! [`ContactParams::rut_memory`](crate::wheel::ContactParams) set, each wheel leaves a trail
//! of its ruts on the ground, and the next wheel on its side (the rear wheel of a four-wheel
//! rover, the middle and rear wheels of a six-wheel one) runs in that trail: where its centre
//! passes within half a wheel width of a trail point, the soil under it follows Wong's
//! unload–reload law down to that rut's depth ([`WheelTerrain::forces_in_rut`]). Without rut
//! memory nothing is recorded and every wheel meets virgin soil.

use super::types::WheelState;
use crate::wheel::{Rut, WheelForces, WheelTerrain};
use std::collections::VecDeque;

/// Spacing of the trail's points along the ground \[m\]: a point is kept each 1 mm of the
/// leading wheel's travel (the deepest rut over that millimetre).
pub const TRAIL_SPACING_M: f64 = 1e-3;

/// Points kept per trail: 2 m of travel at [`TRAIL_SPACING_M`], five times the reference
/// rover's wheelbase.
pub const TRAIL_POINTS: usize = 2000;

/// The trails of one run.
pub(super) struct Ruts<'a> {
    wt: &'a WheelTerrain,
    /// Wheels per side (wheels are numbered front to rear, left side first).
    per_side: usize,
    /// Half the wheel width: the largest offset of a wheel's centre from a trail point at
    /// which it still runs in the rut \[m\].
    reach_m: f64,
    on: bool,
    /// Per wheel, its trail of (ground position, rut), oldest first.
    trails: Vec<VecDeque<([f64; 2], Rut)>>,
}

impl<'a> Ruts<'a> {
    pub(super) fn new(wt: &'a WheelTerrain, wheels: usize) -> Self {
        Ruts {
            wt,
            per_side: (wheels / 2).max(1),
            reach_m: 0.5 * wt.geometry().width_m(),
            on: wt.contact().rut_memory.is_some() && wheels >= 4,
            trails: vec![VecDeque::new(); wheels],
        }
    }

    /// Whether rut memory is on (otherwise nothing is recorded or looked up).
    pub(super) fn on(&self) -> bool {
        self.on
    }

    /// The rut wheel `i` runs in at ground position `at`: the trail point of the wheel ahead
    /// on its side nearest to `at`, if within reach.
    pub(super) fn under(&self, i: usize, at: [f64; 2]) -> Option<Rut> {
        if i % self.per_side == 0 {
            return None;
        }
        let trail = &self.trails[i - 1];
        let mut best: Option<(f64, Rut)> = None;
        // From the newest point back: the distance falls toward the wheel and rises past
        // it; stop 5 cm beyond the nearest point.
        for (p, r) in trail.iter().rev() {
            let d = (p[0] - at[0]).hypot(p[1] - at[1]);
            match best {
                Some((bd, _)) if d > bd + 0.05 => break,
                Some((bd, _)) if d >= bd => {}
                _ => best = Some((d, *r)),
            }
        }
        best.filter(|(d, _)| *d <= self.reach_m).map(|(_, r)| r)
    }

    /// Record the rut wheel `i` leaves at `at` with its contact `state`, having run in `rut`.
    pub(super) fn leave(&mut self, i: usize, at: [f64; 2], state: &WheelState, rut: Option<&Rut>) {
        if i % self.per_side == self.per_side - 1 {
            return;
        }
        let forces = WheelForces {
            sinkage_m: state.sinkage_m,
            ..WheelForces::default()
        };
        let here = self.wt.rut_left(&forces, state.slip, rut);
        let trail = &mut self.trails[i];
        match trail.back_mut() {
            Some((p, r)) if (p[0] - at[0]).hypot(p[1] - at[1]) < TRAIL_SPACING_M => {
                if here.depth_m > r.depth_m {
                    *r = here;
                }
            }
            _ => {
                trail.push_back((at, here));
                if trail.len() > TRAIL_POINTS {
                    trail.pop_front();
                }
            }
        }
    }
}
