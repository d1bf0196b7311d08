//! Properties of the bilinear height map: exact at the nodes, gradient equal to the finite
//! differences of the height, planes reproduced exactly, height continuous across cells.

use proptest::prelude::*;
use rover_physics::terrain::{Edge, GridSpec, HeightMap};

/// A grid of 2..8 × 2..8 nodes with spacings in [0.05, 5] m and heights in [-10, 10] m.
fn map() -> impl Strategy<Value = HeightMap> {
    (
        2usize..8,
        2usize..8,
        0.05f64..5.0,
        0.05f64..5.0,
        -100.0f64..100.0,
        -100.0f64..100.0,
    )
        .prop_flat_map(|(nx, ny, dx, dy, x0, y0)| {
            prop::collection::vec(-10.0f64..10.0, nx * ny)
                .prop_map(move |h| HeightMap::new(GridSpec::new(x0, y0, dx, dy, nx, ny).unwrap(), h).unwrap())
        })
}

proptest! {
    #[test]
    fn exact_at_nodes(m in map()) {
        let g = *m.grid();
        for j in 0..g.ny() {
            for i in 0..g.nx() {
                let h = m.height_m(g.x_m(i), g.y_m(j)).unwrap();
                let node = m.node_m(i, j).unwrap();
                prop_assert!((h - node).abs() <= 1e-12 * (1.0 + node.abs()), "({i},{j}): {h} vs {node}");
            }
        }
    }

    #[test]
    fn gradient_matches_finite_differences(m in map(), ci in 0usize..8, cj in 0usize..8,
                                           u in 0.1f64..0.9, v in 0.1f64..0.9) {
        let g = *m.grid();
        let (i, j) = (ci % (g.nx() - 1), cj % (g.ny() - 1));
        let (x, y) = (g.x_m(i) + u * g.dx_m(), g.y_m(j) + v * g.dy_m());
        let s = m.sample(x, y, Edge::Error).unwrap();
        // Central differences inside the cell (steps 1e-4 of the cell): the bilinear height is
        // linear along each axis, so they are exact up to rounding.
        let (hx, hy) = (1e-4 * g.dx_m(), 1e-4 * g.dy_m());
        let fx = (m.height_m(x + hx, y).unwrap() - m.height_m(x - hx, y).unwrap()) / (2.0 * hx);
        let fy = (m.height_m(x, y + hy).unwrap() - m.height_m(x, y - hy).unwrap()) / (2.0 * hy);
        // Rounding: each height is off by a few ulp of the heights (up to 10 m) plus the
        // slope times the rounding of the coordinate and of its offset from the grid origin
        // (up to ~140 m); the difference of two divides by 2h ≥ 1e-5 m. 16 ulp of margin.
        let tol = |slope: f64, coord: f64, origin: f64, h: f64| {
            16.0 * f64::EPSILON * (10.0 + slope.abs() * (coord.abs() + origin.abs())) / h
        };
        prop_assert!((s.dz_dx - fx).abs() < tol(s.dz_dx, x, g.x0_m(), hx), "dz/dx {} vs FD {fx}", s.dz_dx);
        prop_assert!((s.dz_dy - fy).abs() < tol(s.dz_dy, y, g.y0_m(), hy), "dz/dy {} vs FD {fy}", s.dz_dy);
        let n = s.normal();
        prop_assert!((n.norm() - 1.0).abs() < 1e-12);
        prop_assert!((n.x + s.dz_dx * n.z).abs() < 1e-12 && (n.y + s.dz_dy * n.z).abs() < 1e-12);
    }

    #[test]
    fn plane_is_reproduced_exactly(nx in 2usize..8, ny in 2usize..8, dx in 0.05f64..5.0, dy in 0.05f64..5.0,
                                   a in -50.0f64..50.0, b in -2.0f64..2.0, c in -2.0f64..2.0,
                                   u in 0.0f64..=1.0, v in 0.0f64..=1.0) {
        let g = GridSpec::new(-3.0, 7.0, dx, dy, nx, ny).unwrap();
        let m = HeightMap::from_fn(g, |x, y| a + b * x + c * y).unwrap();
        let (x, y) = (g.x0_m() + u * (g.x_max_m() - g.x0_m()), g.y0_m() + v * (g.y_max_m() - g.y0_m()));
        let s = m.sample(x, y, Edge::Error).unwrap();
        let want = a + b * x + c * y;
        let scale = 1.0 + a.abs() + (b * x).abs() + (c * y).abs();
        prop_assert!((s.height_m - want).abs() < 1e-12 * scale, "{} vs {want}", s.height_m);
        prop_assert!((s.dz_dx - b).abs() < 1e-10 * (1.0 + scale / dx), "{} vs {b}", s.dz_dx);
        prop_assert!((s.dz_dy - c).abs() < 1e-10 * (1.0 + scale / dy), "{} vs {c}", s.dz_dy);
    }

    #[test]
    fn height_is_continuous_across_cell_edges(m in map(), ci in 0usize..6, v in 0.0f64..=1.0) {
        let g = *m.grid();
        // An interior edge between cells: a grid of two columns has none.
        if g.nx() < 3 {
            return Ok(());
        }
        let x = g.x_m(1 + ci % (g.nx() - 2));
        let y = g.y0_m() + v * (g.y_max_m() - g.y0_m());
        let eps = 1e-9 * g.dx_m();
        let left = m.height_m(x - eps, y).unwrap();
        let right = m.height_m(x + eps, y).unwrap();
        // |∂z/∂x| ≤ 20 m / 0.05 m = 400, so the heights 2·eps apart differ by < 1e-6 dx.
        prop_assert!((left - right).abs() < 1e-6 * (1.0 + g.dx_m()), "{left} vs {right}");
    }

    #[test]
    fn clamp_equals_the_boundary_value(m in map(), over in 0.0f64..10.0, v in 0.0f64..=1.0) {
        let g = *m.grid();
        let y = g.y0_m() + v * (g.y_max_m() - g.y0_m());
        let out = m.sample(g.x_max_m() + over, y, Edge::Clamp).unwrap();
        let edge = m.sample(g.x_max_m(), y, Edge::Error).unwrap();
        prop_assert_eq!(out, edge);
        prop_assert_eq!(m.sample(g.x_max_m() + over + 1e-6, y, Edge::Error).is_err(), true);
    }
}
