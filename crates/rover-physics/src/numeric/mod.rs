//! Numerical building blocks: Gauss–Legendre quadrature; sine, cosine and versine of the
//! quadrature nodes in one call.

mod elementary;
mod quadrature;

pub use elementary::sin_cos_vers;
pub use quadrature::GaussLegendre;
