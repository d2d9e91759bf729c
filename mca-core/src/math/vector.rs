//! The small vector vocabulary shared by positions and angular quantities.

use super::Real;
use core::fmt::Debug;
use core::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};
use nalgebra::SVector;

/// A real vector space with a Euclidean inner product: `SVector<Real, N>` and `Real`
/// (the 2D angular "vector").
pub trait VectorSpace:
    Copy
    + Clone
    + Default
    + Debug
    + PartialEq
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Neg<Output = Self>
    + Mul<Real, Output = Self>
    + AddAssign
    + SubAssign
    + 'static
{
    /// The zero element.
    fn zero() -> Self;
    /// Euclidean inner product.
    fn dot(&self, other: &Self) -> Real;
    /// Squared Euclidean norm.
    #[inline]
    fn norm_squared(&self) -> Real {
        self.dot(self)
    }
    /// Euclidean norm.
    #[inline]
    fn norm(&self) -> Real {
        self.norm_squared().sqrt()
    }
    /// True when every component is finite.
    fn is_finite(&self) -> bool;
    /// Number of components.
    fn len() -> usize;
    /// Component `k`.
    fn get(&self, k: usize) -> Real;
    /// Sets component `k`.
    fn set(&mut self, k: usize, value: Real);
}

impl VectorSpace for Real {
    #[inline]
    fn zero() -> Self {
        0.0
    }
    #[inline]
    fn dot(&self, other: &Self) -> Real {
        self * other
    }
    #[inline]
    fn is_finite(&self) -> bool {
        Real::is_finite(*self)
    }
    #[inline]
    fn len() -> usize {
        1
    }
    #[inline]
    fn get(&self, _k: usize) -> Real {
        *self
    }
    #[inline]
    fn set(&mut self, _k: usize, value: Real) {
        *self = value;
    }
}

macro_rules! impl_svector {
    ($n:expr) => {
        impl VectorSpace for SVector<Real, $n> {
            #[inline]
            fn zero() -> Self {
                SVector::<Real, $n>::zeros()
            }
            #[inline]
            fn dot(&self, other: &Self) -> Real {
                nalgebra::Matrix::dot(self, other)
            }
            #[inline]
            fn is_finite(&self) -> bool {
                self.iter().all(|c| c.is_finite())
            }
            #[inline]
            fn len() -> usize {
                $n
            }
            #[inline]
            fn get(&self, k: usize) -> Real {
                self[k]
            }
            #[inline]
            fn set(&mut self, k: usize, value: Real) {
                self[k] = value;
            }
        }
    };
}
impl_svector!(2);
impl_svector!(3);
