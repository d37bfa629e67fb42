//! 3-vectors, 3×3 matrices and rotations over symbolic expressions. Planar models
//! are the special case z = 0 and rotation about z; the difference is kept inside
//! the constructors here ([`Rotation::about`], [`Rotation::planar_angle`]).

pub mod rotation;
pub mod vector;

pub use rotation::{Axis, Frame, Rotation};
pub use vector::{Mat3, Vec3};
