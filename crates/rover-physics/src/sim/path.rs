//! The path a scenario follows and the steering law that follows it: a polyline in the
//! horizontal plane, the projection of a point on it, and pure pursuit on the course over
//! ground (docs/dynamics.md, "Control").

use crate::error::{PhysicsError, Result, positive};

/// A polyline path in the horizontal plane (world x east, y north) \[m\].
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    points: Vec<[f64; 2]>,
    /// Cumulative length at each vertex \[m\].
    s: Vec<f64>,
}

/// Where a point projects on the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// Arc length of the foot point \[m\].
    pub s_m: f64,
    /// Signed cross-track error, positive when the point lies left of the path \[m\].
    pub cross_track_m: f64,
    /// Direction of the path at the foot point, from +x counter-clockwise \[rad\].
    pub tangent_rad: f64,
}

impl Path {
    /// A path through at least two points, no two consecutive ones closer than 1 mm.
    pub fn new(points: Vec<[f64; 2]>) -> Result<Self> {
        if points.len() < 2 {
            return Err(PhysicsError::Inconsistent {
                field: "waypoints".into(),
                reason: format!("a path needs at least 2 waypoints, got {}", points.len()),
            });
        }
        let mut s = vec![0.0];
        for (i, w) in points.windows(2).enumerate() {
            let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            if d.is_nan() || d < 1e-3 {
                return Err(PhysicsError::Inconsistent {
                    field: "waypoints".into(),
                    reason: format!(
                        "waypoints {i} and {} are {d} m apart; they must be at least 1 mm apart",
                        i + 1
                    ),
                });
            }
            s.push(s[i] + d);
        }
        Ok(Path { points, s })
    }

    /// A straight line from `start` of length `length_m` > 0 toward `direction_rad` (from
    /// +x counter-clockwise).
    pub fn straight(start: [f64; 2], direction_rad: f64, length_m: f64) -> Result<Self> {
        positive("length_m", length_m)?;
        let (s, c) = direction_rad.sin_cos();
        Self::new(vec![start, [start[0] + length_m * c, start[1] + length_m * s]])
    }

    /// Total length \[m\].
    pub fn length_m(&self) -> f64 {
        *self.s.last().expect("two points at least")
    }

    /// The vertices.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// Nearest point of the path to (x, y). The last segment is extended beyond its end so
    /// that the error stays defined once the rover overshoots.
    pub fn project(&self, x: f64, y: f64) -> Projection {
        let mut best = (
            f64::INFINITY,
            Projection {
                s_m: 0.0,
                cross_track_m: 0.0,
                tangent_rad: 0.0,
            },
        );
        let n = self.points.len() - 1;
        for i in 0..n {
            let (a, b) = (self.points[i], self.points[i + 1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let len = self.s[i + 1] - self.s[i];
            let (ux, uy) = (dx / len, dy / len);
            let mut t = (x - a[0]) * ux + (y - a[1]) * uy;
            let lo = if i == 0 { f64::NEG_INFINITY } else { 0.0 };
            let hi = if i == n - 1 { f64::INFINITY } else { len };
            t = t.clamp(lo, hi);
            let (px, py) = (a[0] + t * ux, a[1] + t * uy);
            let d = (x - px).hypot(y - py);
            if d < best.0 {
                let cross = ux * (y - a[1]) - uy * (x - a[0]);
                best = (
                    d,
                    Projection {
                        s_m: self.s[i] + t,
                        cross_track_m: cross,
                        tangent_rad: uy.atan2(ux),
                    },
                );
            }
        }
        best.1
    }

    /// The point at arc length s (clamped to the path, extended past the end along the last
    /// segment).
    pub fn point_at(&self, s_m: f64) -> [f64; 2] {
        let n = self.points.len() - 1;
        let i = match self.s.iter().position(|&si| si > s_m) {
            Some(0) => 0,
            Some(k) => (k - 1).min(n - 1),
            None => n - 1,
        };
        let (a, b) = (self.points[i], self.points[i + 1]);
        let len = self.s[i + 1] - self.s[i];
        let t = (s_m - self.s[i]) / len;
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    }
}

/// Pure-pursuit steering (Coulter 1992) on the course over ground.
///
/// The goal point lies a look-ahead distance Ld ahead of the rover's foot point on the
/// path. With α the angle from the rover's *course* (the direction of its velocity over
/// the ground, not its heading) to the goal, the commanded path curvature is
/// κ = 2 sin α / Ld and the yaw-rate command ψ̇ = κ v. Steering the course rather than the
/// heading is the lateral-slip compensation: on a side slope the rover crabs, its heading
/// turned uphill by the slip angle, while its course follows the line. The crab angle is
/// low-pass filtered (time constant 2 s, as a visual-odometry slip estimate would be) so
/// that the fast lateral velocity does not feed back into the steering.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PurePursuit {
    /// Look-ahead distance Ld \[m\].
    pub lookahead_m: f64,
    /// Largest yaw-rate command \[rad/s\].
    pub max_yaw_rate_rad_s: f64,
    /// Whether to steer the course (slip compensation on) or the heading (off).
    pub slip_compensation: bool,
}

impl Default for PurePursuit {
    /// Ld = 1 m (two to three rover lengths; shorter oscillates at 0.05 m/s with skid
    /// steering, longer cuts corners), |ψ̇| ≤ 0.2 rad/s.
    fn default() -> Self {
        PurePursuit {
            lookahead_m: 1.0,
            max_yaw_rate_rad_s: 0.2,
            slip_compensation: true,
        }
    }
}

impl PurePursuit {
    /// Validate.
    pub fn validate(&self) -> Result<()> {
        positive("lookahead_m", self.lookahead_m)?;
        positive("max_yaw_rate_rad_s", self.max_yaw_rate_rad_s)?;
        Ok(())
    }

    /// The direction steered: the heading ψ plus, with slip compensation, the crab angle
    /// (the angle from the heading to the velocity over the ground) \[rad\].
    pub fn steered_direction(&self, heading_rad: f64, crab_rad: f64) -> f64 {
        if self.slip_compensation {
            heading_rad + crab_rad
        } else {
            heading_rad
        }
    }

    /// The yaw-rate command \[rad/s\] for a rover at (x, y) steering the direction
    /// `course_rad` (from [`steered_direction`](Self::steered_direction)) at speed v \[m/s\].
    pub fn yaw_rate(&self, path: &Path, x: f64, y: f64, course_rad: f64, speed_m_s: f64) -> f64 {
        let p = path.project(x, y);
        let goal = path.point_at(p.s_m + self.lookahead_m);
        let course = course_rad;
        let bearing = (goal[1] - y).atan2(goal[0] - x);
        let alpha = crate::solar::wrap_pi(bearing - course);
        let dist = (goal[0] - x).hypot(goal[1] - y).max(1e-6);
        let kappa = 2.0 * alpha.sin() / dist;
        (kappa * speed_m_s).clamp(-self.max_yaw_rate_rad_s, self.max_yaw_rate_rad_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_gives_signed_cross_track() {
        let p = Path::new(vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]).unwrap();
        let a = p.project(5.0, 1.0);
        assert!((a.cross_track_m - 1.0).abs() < 1e-12 && (a.s_m - 5.0).abs() < 1e-12);
        let b = p.project(11.0, 5.0);
        assert!((b.cross_track_m + 1.0).abs() < 1e-12 && (b.s_m - 15.0).abs() < 1e-12);
        assert_eq!(p.point_at(15.0), [10.0, 5.0]);
        assert!((p.length_m() - 20.0).abs() < 1e-12);
    }

    #[test]
    fn pure_pursuit_turns_toward_the_line() {
        let p = Path::straight([0.0, 0.0], 0.0, 30.0).unwrap();
        let c = PurePursuit::default();
        // Left of the line, heading along it: turn right (negative yaw rate).
        assert!(c.yaw_rate(&p, 1.0, 0.2, 0.0, 0.05) < 0.0);
        assert!(c.yaw_rate(&p, 1.0, -0.2, 0.0, 0.05) > 0.0);
        assert_eq!(c.yaw_rate(&p, 1.0, 0.0, 0.0, 0.05), 0.0);
        // A rover crabbing 0.1 rad to the left of its heading steers right to hold the line.
        let course = c.steered_direction(0.0, 0.1);
        assert!(c.yaw_rate(&p, 1.0, 0.0, course, 0.05) < 0.0);
    }
}
