//! Four `f64` lanes in AVX2 registers, for the pair passes that update four pairs at a
//! time (`kinematics_lanes`, `update_lanes`).
//!
//! Every operation is one IEEE operation per lane (add, subtract, multiply, divide,
//! square root, compare, select, sign flip), so a lane gives the bits of the same
//! scalar expression. Nothing is fused or reassociated.
//!
//! These types may only be used inside functions compiled with AVX2 enabled
//! (`#[target_feature(enable = "avx2")]`), entered after the processor was checked.

use crate::math::Real;
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Pairs per group.
pub(super) const W: usize = 4;

/// One number of each of the four pairs.
#[derive(Clone, Copy)]
pub(super) struct F(__m256d);

/// One 3-vector of each of the four pairs, by component.
#[derive(Clone, Copy)]
pub(super) struct V {
    pub(super) x: F,
    pub(super) y: F,
    pub(super) z: F,
}

/// Per-lane flags (all bits set where true).
#[derive(Clone, Copy)]
pub(super) struct Mask(__m256d);

macro_rules! lanewise {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for F {
            type Output = F;
            #[inline(always)]
            fn $f(self, o: F) -> F {
                // SAFETY: only used with AVX2 enabled (module invariant).
                F(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
lanewise!(Add, add, _mm256_add_pd);
lanewise!(Sub, sub, _mm256_sub_pd);
lanewise!(Mul, mul, _mm256_mul_pd);
lanewise!(Div, div, _mm256_div_pd);

impl F {
    #[inline(always)]
    pub(super) fn splat(x: Real) -> F {
        // SAFETY: AVX2 is enabled (module invariant).
        F(unsafe { _mm256_set1_pd(x) })
    }
    #[inline(always)]
    pub(super) fn new(a: [Real; W]) -> F {
        // SAFETY: AVX2 is enabled (module invariant). Built in registers: a vector
        // load of four values just stored one by one would wait for the stores.
        F(unsafe { _mm256_set_pd(a[3], a[2], a[1], a[0]) })
    }
    #[inline(always)]
    pub(super) fn lanes(self) -> [Real; W] {
        let mut a = [0.0; W];
        // SAFETY: AVX2 is enabled (module invariant); writes four values to an array.
        unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }
    #[inline(always)]
    pub(super) fn sqrt(self) -> F {
        // SAFETY: AVX2 is enabled (module invariant).
        F(unsafe { _mm256_sqrt_pd(self.0) })
    }
    /// Lanes where `self > o` (false for NaN, as the scalar comparison).
    #[inline(always)]
    pub(super) fn gt(self, o: F) -> Mask {
        // SAFETY: AVX2 is enabled (module invariant).
        Mask(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
    }
    /// Lanes where `self <= o` (false for NaN).
    #[inline(always)]
    pub(super) fn le(self, o: F) -> Mask {
        // SAFETY: AVX2 is enabled (module invariant).
        Mask(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
    }
    /// Lanes where `self != o` (true for NaN).
    #[inline(always)]
    pub(super) fn ne(self, o: F) -> Mask {
        // SAFETY: AVX2 is enabled (module invariant).
        Mask(unsafe { _mm256_cmp_pd::<_CMP_NEQ_UQ>(self.0, o.0) })
    }
    /// `a` where `m`, else `self`.
    #[inline(always)]
    pub(super) fn or(self, m: Mask, a: F) -> F {
        // SAFETY: AVX2 is enabled (module invariant).
        F(unsafe { _mm256_blendv_pd(self.0, a.0, m.0) })
    }
}

impl Mask {
    #[inline(always)]
    pub(super) fn from_bools(b: [bool; W]) -> Mask {
        let m = b.map(|t| if t { -1i64 } else { 0 });
        // SAFETY: AVX2 is enabled (module invariant).
        Mask(unsafe { _mm256_castsi256_pd(_mm256_set_epi64x(m[3], m[2], m[1], m[0])) })
    }
}

impl Add for V {
    type Output = V;
    #[inline(always)]
    fn add(self, o: V) -> V {
        V {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl Sub for V {
    type Output = V;
    #[inline(always)]
    fn sub(self, o: V) -> V {
        V {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl Mul<F> for V {
    type Output = V;
    #[inline(always)]
    fn mul(self, s: F) -> V {
        V {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl Neg for V {
    type Output = V;
    #[inline(always)]
    fn neg(self) -> V {
        // The sign flip of scalar negation.
        let flip = |f: F| {
            // SAFETY: AVX2 is enabled (module invariant).
            F(unsafe { _mm256_xor_pd(f.0, _mm256_set1_pd(-0.0)) })
        };
        V {
            x: flip(self.x),
            y: flip(self.y),
            z: flip(self.z),
        }
    }
}

impl V {
    /// `a . b` as nalgebra sums it: `(ax bx + ay by) + az bz`.
    #[inline(always)]
    pub(super) fn dot(self, o: V) -> F {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Euclidean norm, `sqrt(a . a)`.
    #[inline(always)]
    pub(super) fn norm(self) -> F {
        self.dot(self).sqrt()
    }
    #[inline(always)]
    pub(super) fn cross(self, o: V) -> V {
        V {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }
    /// `a` where `m`, else `self`.
    #[inline(always)]
    pub(super) fn or(self, m: Mask, a: V) -> V {
        V {
            x: self.x.or(m, a.x),
            y: self.y.or(m, a.y),
            z: self.z.or(m, a.z),
        }
    }
    /// The vectors `at[idx[l]]`.
    #[inline(always)]
    pub(super) fn gather(at: &[[Real; 3]], idx: [usize; W]) -> V {
        let v = idx.map(|i| at[i]);
        V {
            x: F::new(v.map(|a| a[0])),
            y: F::new(v.map(|a| a[1])),
            z: F::new(v.map(|a| a[2])),
        }
    }
    /// The vectors `at[0..W]`.
    #[inline(always)]
    pub(super) fn load(at: &[[Real; 3]]) -> V {
        V::gather(at, [0, 1, 2, 3])
    }
    /// Writes the vectors to `at[0..W]`.
    #[inline(always)]
    pub(super) fn store(self, at: &mut [[Real; 3]]) {
        let (x, y, z) = (self.x.lanes(), self.y.lanes(), self.z.lanes());
        for (l, v) in at[..W].iter_mut().enumerate() {
            *v = [x[l], y[l], z[l]];
        }
    }
}

/// Whether the processor has AVX2 (detected once, then cached by the standard library).
#[inline]
pub(super) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}
