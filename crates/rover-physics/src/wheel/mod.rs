//! The wheel–terrain interaction model (docs/model.md §3, seed §3.1, eqs. 8–21).
//!
//! - [`geometry`]: radius, width and grousers;
//! - [`slip`]: slip ratio and slip angle from the kinematics;
//! - [`stress`]: the pieces of the model as pure functions;
//! - [`WheelTerrain`]: a wheel on a soil, with forces and moments by quadrature;
//! - [`Equilibrium`]: the sinkage that carries a given load.

pub mod equilibrium;
pub mod geometry;
pub mod model;
pub mod slip;
pub mod stress;

pub use equilibrium::Equilibrium;
pub use geometry::{Grousers, WheelGeometry};
pub use model::{
    ContactParams, DEFAULT_NODES, Interface, LugModel, RepetitiveLoading, Rut, ShearMode, WheelForces, WheelTerrain,
    check_operating_point,
};
pub use slip::{slip_angle, slip_ratio, velocity_ratio};
pub use stress::Angles;
