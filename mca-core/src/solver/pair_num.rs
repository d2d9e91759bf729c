//! The numbers a pair formula is computed in: one pair's ([`Real`]), or four pairs' in
//! the lanes of the AVX2 kernels (`lanes::F`). A formula written once over [`PairNum`]
//! puts each lane through the operations of the one-pair loop, in the same order.

use crate::math::Real;
use std::ops::{Add, Div, Mul, Sub};

/// A number of one pair, or of each of four pairs.
pub(super) trait PairNum:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self>
{
    /// The number `x` (in every lane).
    fn of(x: Real) -> Self;
}

impl PairNum for Real {
    #[inline(always)]
    fn of(x: Real) -> Real {
        x
    }
}
