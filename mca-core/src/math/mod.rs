//! The one place where two and three dimensions differ.
//!
//! Generic code names [`Dim::Vector`], [`Dim::AngVector`] and [`Dim::Sym`]; the two
//! zero-sized markers [`D2`] and [`D3`] say what they are. Angular quantities
//! (angular velocity, torque, couples) are a scalar about `z` in 2D and a 3-vector in
//! 3D, so the same expression `J * omega_dot = T` serves both.

mod dim2;
mod dim3;
pub mod small_angle;
mod sym;
mod vector;

pub use dim2::D2;
pub use dim3::D3;
pub use sym::{Sym2, Sym3, SymTensor};
pub use vector::VectorSpace;

use core::fmt::Debug;

/// The floating-point type of the whole workspace.
pub type Real = f64;

/// A spatial dimension, implemented only by the markers [`D2`] and [`D3`].
pub trait Dim: Copy + Clone + Default + Debug + Send + Sync + PartialEq + 'static {
    /// Number of spatial dimensions (2 or 3).
    const N: usize;
    /// Short name used in outputs (`"2d"`, `"3d"`).
    const NAME: &'static str;
    /// Position, velocity and force vectors (m, m/s, N).
    type Vector: VectorSpace;
    /// Angular velocity, torque and couples: `Real` about `z` in 2D, a 3-vector in 3D.
    type AngVector: VectorSpace;
    /// Symmetric stress/strain tensor. The 2D tensor keeps `zz` (plane strain needs it).
    type Sym: SymTensor;
    /// A proper rotation matrix of this dimension.
    type Rotation: Copy + Clone + Debug + Send + Sync + PartialEq;

    /// Vector from its components (`c.len() == N`).
    fn vector(c: &[Real]) -> Self::Vector;
    /// Component `k` of `v`.
    fn component(v: &Self::Vector, k: usize) -> Real;
    /// Sets component `k` of `v`.
    fn set_component(v: &mut Self::Vector, k: usize, value: Real);
    /// Cross product `a x b` (the `z` component in 2D).
    fn cross(a: &Self::Vector, b: &Self::Vector) -> Self::AngVector;
    /// `w x r` for an angular vector `w` (in 2D `w e_z x r`).
    fn ang_cross(w: &Self::AngVector, r: &Self::Vector) -> Self::Vector;
    /// Component of the angular vector along the in-plane direction `n`
    /// (always 0 in 2D, where angular vectors are normal to the plane).
    fn ang_along(w: &Self::AngVector, n: &Self::Vector) -> Real;
    /// Angular vector `s n` along the direction `n` (zero in 2D).
    fn ang_from_axis(n: &Self::Vector, s: Real) -> Self::AngVector;
    /// Symmetric part of the dyad `a (x) b` in this dimension's storage (`zz = 0` in 2D).
    fn sym_dyad(a: &Self::Vector, b: &Self::Vector) -> Self::Sym;
    /// `sigma . n` for a symmetric tensor (in-plane part in 2D).
    fn sym_mul(s: &Self::Sym, n: &Self::Vector) -> Self::Vector;
    /// Rotates a pair vector stored in the frame of normal `n_old` into the frame of
    /// `n_new` by the smallest rotation taking one to the other (the "tilt").
    fn tilt(v: &Self::Vector, n_old: &Self::Vector, n_new: &Self::Vector) -> Self::Vector;
    /// The same tilt for an angular vector (identity in 2D).
    fn tilt_ang(w: &Self::AngVector, n_old: &Self::Vector, n_new: &Self::Vector)
        -> Self::AngVector;
    /// Rotates `v` by `angle` (rad) about the axis `n` (the "twirl"; identity in 2D).
    fn twirl(v: &Self::Vector, n: &Self::Vector, angle: Real) -> Self::Vector;
    /// The same twirl for an angular vector (identity in 2D).
    fn twirl_ang(w: &Self::AngVector, n: &Self::Vector, angle: Real) -> Self::AngVector;
    /// [`Dim::twirl`] of `v` and [`Dim::twirl_ang`] of `w` by the same `angle` (rad)
    /// about `n`, with the same results as the two calls (one sine and cosine).
    #[inline]
    fn twirl_both(
        v: &Self::Vector,
        w: &Self::AngVector,
        n: &Self::Vector,
        angle: Real,
    ) -> (Self::Vector, Self::AngVector) {
        (Self::twirl(v, n, angle), Self::twirl_ang(w, n, angle))
    }
    /// The vectors as `[x, y, z]` arrays in 3D (the same memory); `None` in 2D.
    #[inline]
    fn xyz(_v: &[Self::Vector]) -> Option<&[[Real; 3]]> {
        None
    }
    /// [`Dim::xyz`] for writing.
    #[inline]
    fn xyz_mut(_v: &mut [Self::Vector]) -> Option<&mut [[Real; 3]]> {
        None
    }
    /// The angular vectors as `[x, y, z]` arrays in 3D (the same memory); `None` in 2D.
    #[inline]
    fn ang_xyz(_w: &[Self::AngVector]) -> Option<&[[Real; 3]]> {
        None
    }
    /// [`Dim::ang_xyz`] for writing.
    #[inline]
    fn ang_xyz_mut(_w: &mut [Self::AngVector]) -> Option<&mut [[Real; 3]]> {
        None
    }
    /// The vectors as `[x, y]` arrays in 2D (the same memory); `None` in 3D.
    #[inline]
    fn xy(_v: &[Self::Vector]) -> Option<&[[Real; 2]]> {
        None
    }
    /// [`Dim::xy`] for writing.
    #[inline]
    fn xy_mut(_v: &mut [Self::Vector]) -> Option<&mut [[Real; 2]]> {
        None
    }
    /// The angular quantities as numbers (about `z`) in 2D; `None` in 3D.
    #[inline]
    fn ang_z(_w: &[Self::AngVector]) -> Option<&[Real]> {
        None
    }
    /// [`Dim::ang_z`] for writing.
    #[inline]
    fn ang_z_mut(_w: &mut [Self::AngVector]) -> Option<&mut [Real]> {
        None
    }
    /// Identity rotation.
    fn rotation_identity() -> Self::Rotation;
    /// Rotation from angles in degrees: `[theta]` about `z` in 2D; `[z, y, x]`
    /// intrinsic Tait-Bryan angles (yaw, pitch, roll) in 3D. `None` for a wrong count.
    fn rotation_from_degrees(angles: &[Real]) -> Option<Self::Rotation>;
    /// Rotation of `angle` (rad) about the angular axis `w` (|w| = 1 in 3D; ignored in 2D,
    /// where the axis is `z`).
    fn rotation_about(w: &Self::AngVector, angle: Real) -> Self::Rotation;
    /// `R v`.
    fn rotate(r: &Self::Rotation, v: &Self::Vector) -> Self::Vector;
    /// `R w` for an angular vector (identity in 2D).
    fn rotate_ang(r: &Self::Rotation, w: &Self::AngVector) -> Self::AngVector;
    /// `R S R^T` for a symmetric tensor (in-plane rotation in 2D; `zz` unchanged).
    fn rotate_sym(r: &Self::Rotation, s: &Self::Sym) -> Self::Sym;
    /// Morton (Z-order) key of integer cell coordinates (each below 2^21 in 3D, 2^31 in 2D).
    fn morton(cell: &[u32]) -> u64;
}

/// Convenience: component-wise minimum and maximum over points.
pub fn bounds<D: Dim>(points: &[D::Vector]) -> Option<(D::Vector, D::Vector)> {
    let first = points.first()?;
    let mut lo = *first;
    let mut hi = *first;
    for p in points {
        for k in 0..D::N {
            let c = D::component(p, k);
            if c < D::component(&lo, k) {
                D::set_component(&mut lo, k, c);
            }
            if c > D::component(&hi, k) {
                D::set_component(&mut hi, k, c);
            }
        }
    }
    Some((lo, hi))
}
