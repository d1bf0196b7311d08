//! A regular-grid height map with bilinear height and the exact gradient of that interpolant.

use nalgebra::Vector3;

use crate::error::{PhysicsError, Range, Result, check, positive};

/// Which soil a part of the map is made of. Soils are kept by the caller (a scenario's soil
/// list); a map refers to them by index. For now a map has one soil everywhere; a per-cell
/// soil map can later hold one `SoilId` per cell without changing this type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct SoilId(pub u16);

/// What a query outside the map does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Edge {
    /// An [`PhysicsError::OutOfRange`] naming the coordinate and the map's extent.
    #[default]
    Error,
    /// Clamp the point to the map's boundary first: the height is the boundary's, the
    /// gradient that of the boundary cell. Only where the caller asks for it explicitly.
    Clamp,
}

/// The node layout of a height map: node `(i, j)` (column `i`, row `j`) lies at
/// `x = x0 + i·dx`, `y = y0 + j·dy`. x points east (or along the drive direction of a
/// synthetic map), y north (to the left of a rover driving along +x), z up. Row 0 is the
/// southern edge (smallest y); readers of north-up rasters flip the rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSpec {
    x0_m: f64,
    y0_m: f64,
    dx_m: f64,
    dy_m: f64,
    nx: usize,
    ny: usize,
}

/// Most nodes along one axis (2²⁴): guards `i·dx` against accidental huge sizes.
const MAX_NODES_PER_AXIS: usize = 1 << 24;

impl GridSpec {
    /// A grid of `nx × ny` nodes (at least 2 × 2) from the south-west node `(x0, y0)` \[m\]
    /// with spacings `dx`, `dy` > 0 \[m\].
    pub fn new(x0_m: f64, y0_m: f64, dx_m: f64, dy_m: f64, nx: usize, ny: usize) -> Result<Self> {
        check("x0_m", x0_m, Range::Open(f64::NEG_INFINITY, f64::INFINITY))?;
        check("y0_m", y0_m, Range::Open(f64::NEG_INFINITY, f64::INFINITY))?;
        positive("dx_m", dx_m)?;
        positive("dy_m", dy_m)?;
        for (field, n) in [("nx", nx), ("ny", ny)] {
            if !(2..=MAX_NODES_PER_AXIS).contains(&n) {
                return Err(PhysicsError::OutOfRange {
                    field: field.into(),
                    value: n as f64,
                    range: Range::Closed(2.0, MAX_NODES_PER_AXIS as f64),
                });
            }
        }
        // The map's memory, checked before any caller allocates its heights.
        crate::limits::check_dem_cells(nx, ny)?;
        let spec = Self {
            x0_m,
            y0_m,
            dx_m,
            dy_m,
            nx,
            ny,
        };
        let (x1, y1) = (spec.x_max_m(), spec.y_max_m());
        if !(x1.is_finite() && y1.is_finite()) {
            return Err(PhysicsError::Inconsistent {
                field: "grid".into(),
                reason: format!("the far corner ({x1}, {y1}) m is not finite"),
            });
        }
        Ok(spec)
    }

    /// A square-celled grid covering `[x0, x0 + length] × [y0, y0 + width]` \[m\] with spacing
    /// at most `spacing` \[m\] (the node count is rounded up so the extent is exact).
    pub fn covering(x0_m: f64, y0_m: f64, length_m: f64, width_m: f64, spacing_m: f64) -> Result<Self> {
        positive("length_m", length_m)?;
        positive("width_m", width_m)?;
        positive("spacing_m", spacing_m)?;
        let count = |extent: f64| (extent / spacing_m).ceil().max(1.0);
        let (cx, cy) = (count(length_m), count(width_m));
        if cx >= MAX_NODES_PER_AXIS as f64 || cy >= MAX_NODES_PER_AXIS as f64 {
            return Err(PhysicsError::Inconsistent {
                field: "spacing_m".into(),
                reason: format!("{spacing_m} m gives more than {MAX_NODES_PER_AXIS} nodes per axis"),
            });
        }
        Self::new(
            x0_m,
            y0_m,
            length_m / cx,
            width_m / cy,
            cx as usize + 1,
            cy as usize + 1,
        )
    }

    /// x of the first column \[m\].
    pub fn x0_m(&self) -> f64 {
        self.x0_m
    }
    /// y of the first row \[m\].
    pub fn y0_m(&self) -> f64 {
        self.y0_m
    }
    /// Column spacing \[m\].
    pub fn dx_m(&self) -> f64 {
        self.dx_m
    }
    /// Row spacing \[m\].
    pub fn dy_m(&self) -> f64 {
        self.dy_m
    }
    /// Number of columns (nodes along x).
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Number of rows (nodes along y).
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// x of the last column \[m\].
    pub fn x_max_m(&self) -> f64 {
        self.x0_m + (self.nx - 1) as f64 * self.dx_m
    }
    /// y of the last row \[m\].
    pub fn y_max_m(&self) -> f64 {
        self.y0_m + (self.ny - 1) as f64 * self.dy_m
    }
    /// x of column `i` \[m\].
    pub fn x_m(&self, i: usize) -> f64 {
        self.x0_m + i as f64 * self.dx_m
    }
    /// y of row `j` \[m\].
    pub fn y_m(&self, j: usize) -> f64 {
        self.y0_m + j as f64 * self.dy_m
    }
    /// Whether `(x, y)` lies on the map (boundary included).
    pub fn contains(&self, x_m: f64, y_m: f64) -> bool {
        x_m >= self.x0_m && x_m <= self.x_max_m() && y_m >= self.y0_m && y_m <= self.y_max_m()
    }

    /// Cell and local coordinates of a point: cell `(i, j)` spans columns `i, i+1` and rows
    /// `j, j+1`; `u, v ∈ [0, 1]`. Points on an inner cell edge belong to the cell above/right
    /// of it; the last row and column belong to the last cell.
    fn locate(&self, x_m: f64, y_m: f64, edge: Edge) -> Result<(usize, usize, f64, f64)> {
        let (x, y) = match edge {
            Edge::Error => {
                check("x_m", x_m, Range::Closed(self.x0_m, self.x_max_m()))?;
                check("y_m", y_m, Range::Closed(self.y0_m, self.y_max_m()))?;
                (x_m, y_m)
            }
            Edge::Clamp => {
                check("x_m", x_m, Range::Open(f64::NEG_INFINITY, f64::INFINITY))?;
                check("y_m", y_m, Range::Open(f64::NEG_INFINITY, f64::INFINITY))?;
                (
                    x_m.clamp(self.x0_m, self.x_max_m()),
                    y_m.clamp(self.y0_m, self.y_max_m()),
                )
            }
        };
        let (s, t) = ((x - self.x0_m) / self.dx_m, (y - self.y0_m) / self.dy_m);
        let i = (s.floor().max(0.0) as usize).min(self.nx - 2);
        let j = (t.floor().max(0.0) as usize).min(self.ny - 2);
        Ok((i, j, (s - i as f64).clamp(0.0, 1.0), (t - j as f64).clamp(0.0, 1.0)))
    }
}

/// Height, gradient and unit normal of the map at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Height z \[m\].
    pub height_m: f64,
    /// ∂z/∂x [-].
    pub dz_dx: f64,
    /// ∂z/∂y [-].
    pub dz_dy: f64,
}

impl Sample {
    /// Upward unit normal `(-∂z/∂x, -∂z/∂y, 1) / √(1 + |∇z|²)`.
    pub fn normal(&self) -> Vector3<f64> {
        Vector3::new(-self.dz_dx, -self.dz_dy, 1.0) / (1.0 + self.dz_dx.powi(2) + self.dz_dy.powi(2)).sqrt()
    }

    /// Slope angle `atan |∇z|` \[rad\], in [0, π/2).
    pub fn slope_rad(&self) -> f64 {
        self.dz_dx.hypot(self.dz_dy).atan()
    }
}

/// A height map: heights at the nodes of a [`GridSpec`], finite everywhere, and the soil of
/// the map. Between nodes the height is the bilinear interpolant of the cell's four corners;
/// its gradient is the interpolant's exact derivative (continuous in the cell, jumping across
/// cell edges where the surface has a crease).
#[derive(Debug, Clone, PartialEq)]
pub struct HeightMap {
    grid: GridSpec,
    heights_m: Vec<f64>,
    soil: SoilId,
}

impl HeightMap {
    /// A map from its grid and `nx · ny` heights \[m\], row by row from row 0 (south), each
    /// row west to east. Every height must be finite.
    pub fn new(grid: GridSpec, heights_m: Vec<f64>) -> Result<Self> {
        let n = grid.nx * grid.ny;
        if heights_m.len() != n {
            return Err(PhysicsError::Inconsistent {
                field: "heights_m".into(),
                reason: format!(
                    "{} heights given for a grid of {} × {} = {n} nodes",
                    heights_m.len(),
                    grid.nx,
                    grid.ny
                ),
            });
        }
        if let Some(k) = heights_m.iter().position(|h| !h.is_finite()) {
            return Err(PhysicsError::OutOfRange {
                field: format!("heights_m[row {}, column {}]", k / grid.nx, k % grid.nx),
                value: heights_m[k],
                range: Range::Open(f64::NEG_INFINITY, f64::INFINITY),
            });
        }
        Ok(Self {
            grid,
            heights_m,
            soil: SoilId::default(),
        })
    }

    /// A map whose node heights are `f(x, y)` \[m\].
    pub fn from_fn(grid: GridSpec, mut f: impl FnMut(f64, f64) -> f64) -> Result<Self> {
        let mut h = Vec::with_capacity(grid.nx * grid.ny);
        for j in 0..grid.ny {
            let y = grid.y_m(j);
            h.extend((0..grid.nx).map(|i| f(grid.x_m(i), y)));
        }
        Self::new(grid, h)
    }

    /// The same map made of soil `soil`.
    pub fn with_soil(mut self, soil: SoilId) -> Self {
        self.soil = soil;
        self
    }

    /// The node layout.
    pub fn grid(&self) -> &GridSpec {
        &self.grid
    }

    /// Node heights \[m\], row by row from the south.
    pub fn heights_m(&self) -> &[f64] {
        &self.heights_m
    }

    /// Height of node `(i, j)` (column, row) \[m\]; `None` off the grid.
    pub fn node_m(&self, i: usize, j: usize) -> Option<f64> {
        (i < self.grid.nx && j < self.grid.ny).then(|| self.heights_m[j * self.grid.nx + i])
    }

    /// Lowest and highest node heights \[m\].
    pub fn height_range_m(&self) -> (f64, f64) {
        self.heights_m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &h| (a.min(h), b.max(h)))
    }

    /// The soil at `(x, y)`: the map's one soil for now.
    pub fn soil_at(&self, _x_m: f64, _y_m: f64) -> SoilId {
        self.soil
    }

    /// Height, gradient and normal at `(x, y)` \[m\].
    ///
    /// In cell `(i, j)` with local coordinates `u = (x − xᵢ)/dx`, `v = (y − yⱼ)/dy` and corner
    /// heights `h00, h10, h01, h11`:
    ///
    /// - `z = h00 (1−u)(1−v) + h10 u (1−v) + h01 (1−u) v + h11 u v`
    /// - `∂z/∂x = [(h10 − h00)(1 − v) + (h11 − h01) v] / dx`
    /// - `∂z/∂y = [(h01 − h00)(1 − u) + (h11 − h10) u] / dy`
    ///
    /// Exact at the nodes; reproduces any plane `a + b x + c y` exactly. On a cell edge the
    /// gradient is that of the cell above/right (the last cell on the map's far edges).
    /// Outside the map: an error with [`Edge::Error`], the boundary value with [`Edge::Clamp`].
    pub fn sample(&self, x_m: f64, y_m: f64, edge: Edge) -> Result<Sample> {
        let (i, j, u, v) = self.grid.locate(x_m, y_m, edge)?;
        let nx = self.grid.nx;
        let k = j * nx + i;
        let (h00, h10, h01, h11) = (
            self.heights_m[k],
            self.heights_m[k + 1],
            self.heights_m[k + nx],
            self.heights_m[k + nx + 1],
        );
        let height_m = h00 * (1.0 - u) * (1.0 - v) + h10 * u * (1.0 - v) + h01 * (1.0 - u) * v + h11 * u * v;
        let dz_dx = ((h10 - h00) * (1.0 - v) + (h11 - h01) * v) / self.grid.dx_m;
        let dz_dy = ((h01 - h00) * (1.0 - u) + (h11 - h10) * u) / self.grid.dy_m;
        Ok(Sample { height_m, dz_dx, dz_dy })
    }

    /// Height at `(x, y)` \[m\]; an error outside the map (see [`HeightMap::sample`]).
    pub fn height_m(&self, x_m: f64, y_m: f64) -> Result<f64> {
        Ok(self.sample(x_m, y_m, Edge::Error)?.height_m)
    }

    /// Gradient `(∂z/∂x, ∂z/∂y)` at `(x, y)`; an error outside the map.
    pub fn gradient(&self, x_m: f64, y_m: f64) -> Result<(f64, f64)> {
        let s = self.sample(x_m, y_m, Edge::Error)?;
        Ok((s.dz_dx, s.dz_dy))
    }

    /// Upward unit normal at `(x, y)`; an error outside the map.
    pub fn normal(&self, x_m: f64, y_m: f64) -> Result<Vector3<f64>> {
        Ok(self.sample(x_m, y_m, Edge::Error)?.normal())
    }

    /// Height, gradient and normal at `(x, y)` from the bicubic (Catmull–Rom) interpolant of
    /// the nodes \[m\]: the tensor product of the cubic convolution kernel of Keys (1981,
    /// *Cubic convolution interpolation for digital image processing*, IEEE Trans. ASSP 29,
    /// 1153) with a = −1/2. It passes through the nodes, reproduces planes (and quadratics)
    /// exactly, and is C¹: its gradient, and so the normal, is continuous across cell edges,
    /// which the bilinear [`sample`](Self::sample) is not. It reads the 4 × 4 nodes around
    /// the cell; beyond the map's edges the nodes are extended linearly (a ghost node
    /// `2 z₀ − z₁`), which keeps planes exact up to the edge. Outside the map: as
    /// [`sample`](Self::sample).
    pub fn sample_bicubic(&self, x_m: f64, y_m: f64, edge: Edge) -> Result<Sample> {
        let (i, j, u, v) = self.grid.locate(x_m, y_m, edge)?;
        Ok(self.bicubic_in_cell(i, j, u, v))
    }

    /// [`sample_bicubic`](Self::sample_bicubic) clamped to the map, for a caller that has
    /// checked the point (the wheel contact's inner loop). A non-finite coordinate gives a
    /// non-finite sample.
    pub fn sample_bicubic_clamped(&self, x_m: f64, y_m: f64) -> Sample {
        let g = &self.grid;
        if !(x_m.is_finite() && y_m.is_finite()) {
            return Sample {
                height_m: f64::NAN,
                dz_dx: f64::NAN,
                dz_dy: f64::NAN,
            };
        }
        let s = ((x_m - g.x0_m) / g.dx_m).clamp(0.0, (g.nx - 1) as f64);
        let t = ((y_m - g.y0_m) / g.dy_m).clamp(0.0, (g.ny - 1) as f64);
        let i = (s as usize).min(g.nx - 2);
        let j = (t as usize).min(g.ny - 2);
        self.bicubic_in_cell(i, j, s - i as f64, t - j as f64)
    }

    /// [`sample_bicubic_clamped`](Self::sample_bicubic_clamped) at many points, into `out`
    /// (cleared first): the same surface, evaluated from each cell's polynomial
    /// coefficients, which are kept for the last few cells visited (neighbouring points, as
    /// along a wheel's rim, mostly share a cell).
    pub fn sample_bicubic_many(&self, points: &[[f64; 2]], out: &mut Vec<Sample>) {
        let g = &self.grid;
        out.clear();
        let mut cache: [CellPolynomial; 4] = [((usize::MAX, 0), [[0.0; 4]; 4]); 4];
        let mut next = 0;
        for &[x, y] in points {
            if !(x.is_finite() && y.is_finite()) {
                out.push(Sample {
                    height_m: f64::NAN,
                    dz_dx: f64::NAN,
                    dz_dy: f64::NAN,
                });
                continue;
            }
            let s = ((x - g.x0_m) / g.dx_m).clamp(0.0, (g.nx - 1) as f64);
            let t = ((y - g.y0_m) / g.dy_m).clamp(0.0, (g.ny - 1) as f64);
            let i = (s as usize).min(g.nx - 2);
            let j = (t as usize).min(g.ny - 2);
            let (u, v) = (s - i as f64, t - j as f64);
            let c = match cache.iter().position(|e| e.0 == (i, j)) {
                Some(k) => &cache[k].1,
                None => {
                    cache[next] = ((i, j), self.cell_polynomial(i, j));
                    let k = next;
                    next = (next + 1) % cache.len();
                    &cache[k].1
                }
            };
            // z = Σ_q v^q P_q(u), P_q(u) = Σ_p c[q][p] u^p.
            let mut p = [0.0; 4];
            let mut dp = [0.0; 4];
            for q in 0..4 {
                let r = &c[q];
                p[q] = r[0] + u * (r[1] + u * (r[2] + u * r[3]));
                dp[q] = r[1] + u * (2.0 * r[2] + u * 3.0 * r[3]);
            }
            let z = p[0] + v * (p[1] + v * (p[2] + v * p[3]));
            let zu = dp[0] + v * (dp[1] + v * (dp[2] + v * dp[3]));
            let zv = p[1] + v * (2.0 * p[2] + v * 3.0 * p[3]);
            out.push(Sample {
                height_m: z,
                dz_dx: zu / g.dx_m,
                dz_dy: zv / g.dy_m,
            });
        }
    }

    /// The 4 × 4 nodes around cell (i, j), rows j−1..j+2, columns i−1..i+2, with the linear
    /// ghost nodes beyond the map's edges.
    fn cell_nodes(&self, i: usize, j: usize) -> [[f64; 4]; 4] {
        let (nx, ny) = (self.grid.nx, self.grid.ny);
        let h = &self.heights_m;
        let cols = |jj: usize| -> [f64; 4] {
            let r = &h[jj * nx..(jj + 1) * nx];
            let c1 = r[i];
            let c2 = r[i + 1];
            let c0 = if i > 0 { r[i - 1] } else { 2.0 * c1 - c2 };
            let c3 = if i + 2 < nx { r[i + 2] } else { 2.0 * c2 - c1 };
            [c0, c1, c2, c3]
        };
        let r1 = cols(j);
        let r2 = cols(j + 1);
        let r0 = if j > 0 {
            cols(j - 1)
        } else {
            std::array::from_fn(|k| 2.0 * r1[k] - r2[k])
        };
        let r3 = if j + 2 < ny {
            cols(j + 2)
        } else {
            std::array::from_fn(|k| 2.0 * r2[k] - r1[k])
        };
        [r0, r1, r2, r3]
    }

    /// Coefficients c\[q\]\[p\] of u^p v^q of the bicubic in cell (i, j): C = B H Bᵀ with B
    /// the Catmull–Rom basis (rows: powers, columns: nodes) and H the cell's nodes.
    fn cell_polynomial(&self, i: usize, j: usize) -> [[f64; 4]; 4] {
        const B: [[f64; 4]; 4] = [
            [0.0, 1.0, 0.0, 0.0],
            [-0.5, 0.0, 0.5, 0.0],
            [1.0, -2.5, 2.0, -0.5],
            [-0.5, 1.5, -1.5, 0.5],
        ];
        let h = self.cell_nodes(i, j);
        // T[b][p] = Σ_a H[b][a] B[p][a]; C[q][p] = Σ_b B[q][b] T[b][p].
        let mut t = [[0.0; 4]; 4];
        for b in 0..4 {
            for p in 0..4 {
                t[b][p] = (0..4).map(|a| h[b][a] * B[p][a]).sum();
            }
        }
        let mut c = [[0.0; 4]; 4];
        for q in 0..4 {
            for p in 0..4 {
                c[q][p] = (0..4).map(|b| B[q][b] * t[b][p]).sum();
            }
        }
        c
    }

    fn bicubic_in_cell(&self, i: usize, j: usize, u: f64, v: f64) -> Sample {
        let (wu, du) = catmull_rom(u);
        let (wv, dv) = catmull_rom(v);
        let rows = self.cell_nodes(i, j);
        let (mut z, mut zx, mut zy) = (0.0, 0.0, 0.0);
        for (b, row) in rows.iter().enumerate() {
            let along = wu[0] * row[0] + wu[1] * row[1] + wu[2] * row[2] + wu[3] * row[3];
            let slope = du[0] * row[0] + du[1] * row[1] + du[2] * row[2] + du[3] * row[3];
            z += wv[b] * along;
            zx += wv[b] * slope;
            zy += dv[b] * along;
        }
        Sample {
            height_m: z,
            dz_dx: zx / self.grid.dx_m,
            dz_dy: zy / self.grid.dy_m,
        }
    }

    /// The map with `dz` \[m\] added to every height (e.g. to refer a DEM's planetary radii to
    /// a local datum).
    pub fn shifted(mut self, dz_m: f64) -> Result<Self> {
        check("dz_m", dz_m, Range::Open(f64::NEG_INFINITY, f64::INFINITY))?;
        self.heights_m.iter_mut().for_each(|h| *h += dz_m);
        Ok(self)
    }

    /// Add `f(x, y)` [m] to every node height (generators compose terrains this way).
    pub(crate) fn add_fn(&mut self, x_range: (f64, f64), y_range: (f64, f64), mut f: impl FnMut(f64, f64) -> f64) {
        let g = self.grid;
        let col = |x: f64| ((x - g.x0_m) / g.dx_m).clamp(0.0, (g.nx - 1) as f64);
        let row = |y: f64| ((y - g.y0_m) / g.dy_m).clamp(0.0, (g.ny - 1) as f64);
        let (i0, i1) = (col(x_range.0).floor() as usize, col(x_range.1).ceil() as usize);
        let (j0, j1) = (row(y_range.0).floor() as usize, row(y_range.1).ceil() as usize);
        for j in j0..=j1 {
            let y = g.y_m(j);
            for i in i0..=i1 {
                self.heights_m[j * g.nx + i] += f(g.x_m(i), y);
            }
        }
    }
}

/// A cell (i, j) and the coefficients of its bicubic polynomial.
type CellPolynomial = ((usize, usize), [[f64; 4]; 4]);

/// Catmull–Rom weights of the nodes −1, 0, 1, 2 at `t ∈ [0, 1]` and their derivatives in t.
fn catmull_rom(t: f64) -> ([f64; 4], [f64; 4]) {
    let (t2, t3) = (t * t, t * t * t);
    (
        [
            0.5 * (-t + 2.0 * t2 - t3),
            0.5 * (2.0 - 5.0 * t2 + 3.0 * t3),
            0.5 * (t + 4.0 * t2 - 3.0 * t3),
            0.5 * (-t2 + t3),
        ],
        [
            0.5 * (-1.0 + 4.0 * t - 3.0 * t2),
            0.5 * (-10.0 * t + 9.0 * t2),
            0.5 * (1.0 + 8.0 * t - 9.0 * t2),
            0.5 * (-2.0 * t + 3.0 * t2),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn grid() -> GridSpec {
        GridSpec::new(-1.0, 2.0, 0.5, 0.25, 5, 4).unwrap()
    }

    #[test]
    fn construction_is_validated() {
        assert!(
            GridSpec::new(0.0, 0.0, 0.0, 1.0, 3, 3)
                .unwrap_err()
                .to_string()
                .contains("dx_m")
        );
        assert!(
            GridSpec::new(0.0, 0.0, 1.0, -1.0, 3, 3)
                .unwrap_err()
                .to_string()
                .contains("dy_m")
        );
        assert!(
            GridSpec::new(0.0, 0.0, 1.0, 1.0, 1, 3)
                .unwrap_err()
                .to_string()
                .contains("nx")
        );
        assert!(
            GridSpec::new(0.0, 0.0, 1.0, 1.0, 3, 1)
                .unwrap_err()
                .to_string()
                .contains("ny")
        );
        assert!(GridSpec::new(f64::NAN, 0.0, 1.0, 1.0, 3, 3).is_err());
        let e = HeightMap::new(grid(), vec![0.0; 19]).unwrap_err().to_string();
        assert!(e.contains("19 heights") && e.contains("20 nodes"), "{e}");
        let mut h = vec![0.0; 20];
        h[7] = f64::NAN;
        let e = HeightMap::new(grid(), h).unwrap_err().to_string();
        assert!(e.contains("row 1, column 2"), "{e}");
    }

    #[test]
    fn outside_is_an_error_unless_clamped() {
        let m = HeightMap::from_fn(grid(), |x, y| x + 2.0 * y).unwrap();
        let e = m.height_m(1.5, 2.0).unwrap_err().to_string();
        assert!(e.contains("x_m = 1.5") && e.contains("[-1, 1]"), "{e}");
        assert!(m.height_m(0.0, 1.9).unwrap_err().to_string().contains("y_m"));
        assert!(m.height_m(f64::NAN, 2.0).is_err());
        let c = m.sample(1.5, 1.0, Edge::Clamp).unwrap();
        assert_relative_eq!(c.height_m, 1.0 + 2.0 * 2.0, epsilon = 1e-12);
        assert!(m.sample(f64::INFINITY, 2.0, Edge::Clamp).is_err());
        // The far corner is on the map.
        assert_relative_eq!(m.height_m(1.0, 2.75).unwrap(), 1.0 + 5.5, epsilon = 1e-12);
    }

    #[test]
    fn covering_grid_spans_the_extent_exactly() {
        let g = GridSpec::covering(0.0, -5.0, 30.0, 10.0, 0.7).unwrap();
        assert_relative_eq!(g.x_max_m(), 30.0, epsilon = 1e-9);
        assert_relative_eq!(g.y_max_m(), 5.0, epsilon = 1e-9);
        assert!(g.dx_m() <= 0.7 && g.dy_m() <= 0.7);
    }

    #[test]
    fn normal_of_a_tilted_plane() {
        let m = HeightMap::from_fn(grid(), |x, _| 0.1 * x).unwrap();
        let n = m.normal(0.1, 2.3).unwrap();
        assert_relative_eq!(n.norm(), 1.0, epsilon = 1e-12);
        assert_relative_eq!(n.x, -0.1 / 1.01f64.sqrt(), epsilon = 1e-12);
        let s = m.sample(0.1, 2.3, Edge::Error).unwrap();
        assert_relative_eq!(s.slope_rad(), 0.1f64.atan(), epsilon = 1e-12);
    }

    #[test]
    fn soil_is_one_per_map() {
        let m = HeightMap::from_fn(grid(), |_, _| 0.0).unwrap().with_soil(SoilId(3));
        assert_eq!(m.soil_at(0.0, 2.0), SoilId(3));
    }

    #[test]
    fn bicubic_is_exact_at_nodes_and_on_planes_and_quadratics() {
        let g = GridSpec::new(-1.0, 2.0, 0.5, 0.25, 7, 6).unwrap();
        let wavy = HeightMap::from_fn(g, |x, y| (3.0 * x).sin() + (2.0 * y).cos()).unwrap();
        for (i, j) in [(0, 0), (3, 2), (6, 5), (1, 4)] {
            let s = wavy.sample_bicubic(g.x_m(i), g.y_m(j), Edge::Error).unwrap();
            assert_relative_eq!(s.height_m, wavy.node_m(i, j).unwrap(), epsilon = 1e-12);
        }
        // Planes everywhere, edges included (the linear ghost nodes); quadratics inside.
        let plane = HeightMap::from_fn(g, |x, y| 0.3 + 0.2 * x - 0.7 * y).unwrap();
        let quad = HeightMap::from_fn(g, |x, y| x * x - 0.5 * x * y + 2.0 * y * y).unwrap();
        for (x, y) in [(-1.0, 2.0), (-0.83, 2.11), (0.1, 2.3), (1.99, 3.25), (1.4, 2.9)] {
            let s = plane.sample_bicubic(x, y, Edge::Error).unwrap();
            assert_relative_eq!(s.height_m, 0.3 + 0.2 * x - 0.7 * y, epsilon = 1e-12);
            assert_relative_eq!(s.dz_dx, 0.2, epsilon = 1e-12);
            assert_relative_eq!(s.dz_dy, -0.7, epsilon = 1e-12);
        }
        for (x, y) in [(-0.3, 2.6), (0.1, 2.3), (0.77, 2.8)] {
            let s = quad.sample_bicubic(x, y, Edge::Error).unwrap();
            assert_relative_eq!(s.height_m, x * x - 0.5 * x * y + 2.0 * y * y, epsilon = 1e-12);
            assert_relative_eq!(s.dz_dx, 2.0 * x - 0.5 * y, epsilon = 1e-12);
            assert_relative_eq!(s.dz_dy, -0.5 * x + 4.0 * y, epsilon = 1e-12);
        }
    }

    /// The bilinear gradient jumps across a cell edge where the surface bends; the bicubic
    /// one does not (C¹), and it is the derivative of the bicubic height.
    #[test]
    fn bicubic_gradient_is_continuous_across_cell_edges() {
        let g = GridSpec::new(0.0, 0.0, 0.1, 0.1, 12, 12).unwrap();
        let m = HeightMap::from_fn(g, |x, y| 0.03 * (6.0 * x).sin() + 0.02 * (5.0 * y).cos()).unwrap();
        let e = 1e-9;
        let (x, y) = (0.5, 0.43);
        let (lo, hi) = (
            m.sample(x - e, y, Edge::Error).unwrap(),
            m.sample(x + e, y, Edge::Error).unwrap(),
        );
        assert!(
            (hi.dz_dx - lo.dz_dx).abs() > 1e-3,
            "bilinear jumps: {} {}",
            lo.dz_dx,
            hi.dz_dx
        );
        let (lo, hi) = (
            m.sample_bicubic(x - e, y, Edge::Error).unwrap(),
            m.sample_bicubic(x + e, y, Edge::Error).unwrap(),
        );
        assert!((hi.dz_dx - lo.dz_dx).abs() < 1e-7, "bicubic: {} {}", lo.dz_dx, hi.dz_dx);
        let (x, y) = (0.43, 0.7);
        let (lo, hi) = (
            m.sample_bicubic(x, y - e, Edge::Error).unwrap(),
            m.sample_bicubic(x, y + e, Edge::Error).unwrap(),
        );
        assert!((hi.dz_dy - lo.dz_dy).abs() < 1e-7);
        let h = 1e-6;
        for (x, y) in [(0.37, 0.52), (0.61, 0.18)] {
            let s = m.sample_bicubic(x, y, Edge::Error).unwrap();
            let fx = (m.sample_bicubic(x + h, y, Edge::Error).unwrap().height_m
                - m.sample_bicubic(x - h, y, Edge::Error).unwrap().height_m)
                / (2.0 * h);
            let fy = (m.sample_bicubic(x, y + h, Edge::Error).unwrap().height_m
                - m.sample_bicubic(x, y - h, Edge::Error).unwrap().height_m)
                / (2.0 * h);
            assert_relative_eq!(s.dz_dx, fx, epsilon = 1e-7);
            assert_relative_eq!(s.dz_dy, fy, epsilon = 1e-7);
        }
    }

    /// The batched evaluation from cell polynomials is the same surface.
    #[test]
    fn bicubic_many_matches_bicubic() {
        let g = GridSpec::new(-1.0, 2.0, 0.3, 0.2, 9, 8).unwrap();
        let m = HeightMap::from_fn(g, |x, y| (2.0 * x).sin() * (3.0 * y).cos() + 0.1 * x * y).unwrap();
        let pts: Vec<[f64; 2]> = (0..200)
            .map(|k| {
                let t = k as f64 / 199.0;
                [-1.0 + 2.4 * t, 2.0 + 1.4 * (7.0 * t).sin().abs()]
            })
            .collect();
        let mut out = Vec::new();
        m.sample_bicubic_many(&pts, &mut out);
        for (p, s) in pts.iter().zip(&out) {
            let e = m.sample_bicubic_clamped(p[0], p[1]);
            assert_relative_eq!(s.height_m, e.height_m, epsilon = 1e-12);
            assert_relative_eq!(s.dz_dx, e.dz_dx, epsilon = 1e-11);
            assert_relative_eq!(s.dz_dy, e.dz_dy, epsilon = 1e-11);
        }
    }
}
