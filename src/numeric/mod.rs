//! Numerical kernels: planar vector helpers, arithmetic over SIMD lanes, and dense LU
//! factorisation of the small systems of planar linkages. nalgebra is named in [`planar`] only.

pub(crate) mod lanes;
pub(crate) mod lu;
pub mod planar;

pub use planar::{Vec2, Vec3};
