//! Four `f64` lanes in AVX2 registers, for the pair passes that update four pairs at a
//! time (`kinematics_lanes`, `kinematics_lanes_2d`, `update_lanes`, `plastic_split_lanes`).
//!
//! Every operation is one IEEE operation per lane (add, subtract, multiply, divide,
//! square root, compare, select, sign flip), so a lane gives the bits of the same
//! scalar expression. Nothing is fused or reassociated.
//!
//! These types may only be used inside functions compiled with AVX2 enabled
//! (`#[target_feature(enable = "avx2")]`), entered after the processor was checked.

use super::pair_class::PairConstants;
use crate::material::SplitConstants;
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

/// One 2-vector of each of the four pairs, by component.
#[derive(Clone, Copy)]
pub(super) struct V2 {
    pub(super) x: F,
    pub(super) y: F,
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

impl super::pair_num::PairNum for F {
    #[inline(always)]
    fn of(x: Real) -> F {
        F::splat(x)
    }
}

impl Neg for F {
    type Output = F;
    /// The sign flip of scalar negation.
    #[inline(always)]
    fn neg(self) -> F {
        // SAFETY: AVX2 is enabled (module invariant).
        F(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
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

/// Component by component: `+`, `-`, scaling by a number, negation and selection of
/// the vectors of the four pairs.
macro_rules! componentwise {
    ($v:ident { $($c:ident),+ }) => {
        impl Add for $v {
            type Output = $v;
            #[inline(always)]
            fn add(self, o: $v) -> $v {
                $v { $($c: self.$c + o.$c),+ }
            }
        }
        impl Sub for $v {
            type Output = $v;
            #[inline(always)]
            fn sub(self, o: $v) -> $v {
                $v { $($c: self.$c - o.$c),+ }
            }
        }
        impl Mul<F> for $v {
            type Output = $v;
            #[inline(always)]
            fn mul(self, s: F) -> $v {
                $v { $($c: self.$c * s),+ }
            }
        }
        impl Neg for $v {
            type Output = $v;
            #[inline(always)]
            fn neg(self) -> $v {
                $v { $($c: -self.$c),+ }
            }
        }
        impl $v {
            /// `a` where `m`, else `self`.
            #[inline(always)]
            pub(super) fn or(self, m: Mask, a: $v) -> $v {
                $v { $($c: self.$c.or(m, a.$c)),+ }
            }
        }
    };
}
componentwise!(V { x, y, z });
componentwise!(V2 { x, y });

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
    /// The vectors `at[idx[l]]`: the `x y` of each as one 16-byte load, interleaved
    /// into `x` and `y`, and the four `z`.
    #[inline(always)]
    pub(super) fn gather(at: &[[Real; 3]], idx: [usize; W]) -> V {
        let v: [&[Real; 3]; W] = idx.map(|i| &at[i]);
        // SAFETY: each pointer is to a (bounds-checked) vector of three values.
        let V2 { x, y } = unsafe { V2::gather_xy(v.map(|a| a.as_ptr())) };
        V {
            x,
            y,
            z: F::new(v.map(|a| a[2])),
        }
    }
    /// The vectors `at[0..W]`: three loads of the twelve values and a transpose.
    #[inline(always)]
    pub(super) fn load(at: &[[Real; 3]]) -> V {
        let at = &at[..W];
        // SAFETY: AVX2 is enabled (module invariant); the four vectors are twelve
        // contiguous values, read unaligned. `m0 = x0 y0 z0 x1`, `m1 = y1 z1 x2 y2`,
        // `m2 = z2 x3 y3 z3`.
        unsafe {
            let p = at.as_ptr().cast::<Real>();
            let (m0, m1, m2) = (
                _mm256_loadu_pd(p),
                _mm256_loadu_pd(p.add(4)),
                _mm256_loadu_pd(p.add(8)),
            );
            let u0 = _mm256_blend_pd(m0, m1, 0b1100); // x0 y0 x2 y2
            let u1 = _mm256_permute2f128_pd(m0, m2, 0x21); // z0 x1 z2 x3
            let u2 = _mm256_blend_pd(m1, m2, 0b1100); // y1 z1 y3 z3
            V {
                x: F(_mm256_blend_pd(u0, u1, 0b1010)),
                y: F(_mm256_shuffle_pd(u0, u2, 0b0101)),
                z: F(_mm256_blend_pd(u1, u2, 0b1010)),
            }
        }
    }
    /// Writes the vectors to `at[0..W]`: the transpose of [`V::load`], three stores.
    #[inline(always)]
    pub(super) fn store(self, at: &mut [[Real; 3]]) {
        let at = &mut at[..W];
        let (x, y, z) = (self.x.0, self.y.0, self.z.0);
        // SAFETY: as in `load`, writing the twelve values of `at`.
        unsafe {
            let u0 = _mm256_shuffle_pd(x, y, 0b0000); // x0 y0 x2 y2
            let u1 = _mm256_blend_pd(z, x, 0b1010); // z0 x1 z2 x3
            let u2 = _mm256_shuffle_pd(y, z, 0b1111); // y1 z1 y3 z3
            let p = at.as_mut_ptr().cast::<Real>();
            _mm256_storeu_pd(p, _mm256_permute2f128_pd(u0, u1, 0x20));
            _mm256_storeu_pd(p.add(4), _mm256_blend_pd(u2, u0, 0b1100));
            _mm256_storeu_pd(p.add(8), _mm256_permute2f128_pd(u1, u2, 0x31));
        }
    }
}

impl V2 {
    /// `a . b` as nalgebra sums it: `ax bx + ay by`.
    #[inline(always)]
    pub(super) fn dot(self, o: V2) -> F {
        self.x * o.x + self.y * o.y
    }
    /// Euclidean norm, `sqrt(a . a)`.
    #[inline(always)]
    pub(super) fn norm(self) -> F {
        self.dot(self).sqrt()
    }
    /// `x0 y0 x2 y2` and `x1 y1 x3 y3` into the `x` and `y` of the four vectors.
    #[inline(always)]
    fn from_halves(a: __m256d, b: __m256d) -> V2 {
        // SAFETY: AVX2 is enabled (module invariant).
        unsafe {
            V2 {
                x: F(_mm256_unpacklo_pd(a, b)),
                y: F(_mm256_unpackhi_pd(a, b)),
            }
        }
    }
    /// The vectors `at[idx[l]]`: one 16-byte load each, interleaved into `x` and `y`.
    #[inline(always)]
    pub(super) fn gather(at: &[[Real; 2]], idx: [usize; W]) -> V2 {
        // SAFETY: each pointer is to a (bounds-checked) vector of two values.
        unsafe { V2::gather_xy(idx.map(|i| at[i].as_ptr())) }
    }
    /// The two values at each of the four pointers as the `x` and `y` of the four
    /// vectors: one 16-byte load each, interleaved.
    ///
    /// # Safety
    /// Each pointer can be read for two values (unaligned).
    #[inline(always)]
    unsafe fn gather_xy(at: [*const Real; W]) -> V2 {
        // SAFETY: AVX2 is enabled (module invariant); the reads are the caller's
        // contract.
        unsafe {
            let xy = at.map(|p| _mm_loadu_pd(p));
            V2::from_halves(
                _mm256_insertf128_pd(_mm256_castpd128_pd256(xy[0]), xy[2], 1),
                _mm256_insertf128_pd(_mm256_castpd128_pd256(xy[1]), xy[3], 1),
            )
        }
    }
    /// The vectors `at[0..W]`: two loads of the eight values and a transpose.
    #[inline(always)]
    pub(super) fn load(at: &[[Real; 2]]) -> V2 {
        let at = &at[..W];
        // SAFETY: AVX2 is enabled (module invariant); the four vectors are eight
        // contiguous values, read unaligned. `m0 = x0 y0 x1 y1`, `m1 = x2 y2 x3 y3`.
        unsafe {
            let p = at.as_ptr().cast::<Real>();
            let (m0, m1) = (_mm256_loadu_pd(p), _mm256_loadu_pd(p.add(4)));
            V2::from_halves(
                _mm256_permute2f128_pd(m0, m1, 0x20),
                _mm256_permute2f128_pd(m0, m1, 0x31),
            )
        }
    }
    /// Writes the vectors to `at[0..W]`: the transpose of [`V2::load`], two stores.
    #[inline(always)]
    pub(super) fn store(self, at: &mut [[Real; 2]]) {
        let at = &mut at[..W];
        // SAFETY: as in `load`, writing the eight values of `at`.
        unsafe {
            let a = _mm256_unpacklo_pd(self.x.0, self.y.0); // x0 y0 x2 y2
            let b = _mm256_unpackhi_pd(self.x.0, self.y.0); // x1 y1 x3 y3
            let p = at.as_mut_ptr().cast::<Real>();
            _mm256_storeu_pd(p, _mm256_permute2f128_pd(a, b, 0x20));
            _mm256_storeu_pd(p.add(4), _mm256_permute2f128_pd(a, b, 0x31));
        }
    }
}

/// The quantity of each of the four pairs that one element of a pair array holds (a
/// 3-vector, a 2-vector or a number), so that a kernel is written once for 3D and 2D.
pub(super) trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<F, Output = Self>
{
    /// One element of the arrays: `[x, y, z]`, `[x, y]` or a number.
    type Elem: Copy;
    /// The elements `at[0..W]`.
    fn load(at: &[Self::Elem]) -> Self;
    /// Writes the four to `at[0..W]`.
    fn store(self, at: &mut [Self::Elem]);
    /// The elements `at[idx[l]]`.
    fn gather(at: &[Self::Elem], idx: [usize; W]) -> Self;
    /// The dot product (the product of numbers), summed as nalgebra sums it.
    fn dot(self, o: Self) -> F;
    /// `a` where `m`, else `self`.
    fn or(self, m: Mask, a: Self) -> Self;
}

/// Implements [`Lane`] with the type's own methods.
macro_rules! lane_by_methods {
    ($v:ident, $elem:ty) => {
        impl Lane for $v {
            type Elem = $elem;
            #[inline(always)]
            fn load(at: &[$elem]) -> $v {
                $v::load(at)
            }
            #[inline(always)]
            fn store(self, at: &mut [$elem]) {
                $v::store(self, at)
            }
            #[inline(always)]
            fn gather(at: &[$elem], idx: [usize; W]) -> $v {
                $v::gather(at, idx)
            }
            #[inline(always)]
            fn dot(self, o: $v) -> F {
                $v::dot(self, o)
            }
            #[inline(always)]
            fn or(self, m: Mask, a: $v) -> $v {
                $v::or(self, m, a)
            }
        }
    };
}
lane_by_methods!(V, [Real; 3]);
lane_by_methods!(V2, [Real; 2]);

impl Lane for F {
    type Elem = Real;
    #[inline(always)]
    fn load(at: &[Real]) -> F {
        let at = &at[..W];
        F::new([at[0], at[1], at[2], at[3]])
    }
    #[inline(always)]
    fn store(self, at: &mut [Real]) {
        at[..W].copy_from_slice(&self.lanes());
    }
    #[inline(always)]
    fn gather(at: &[Real], idx: [usize; W]) -> F {
        F::new(idx.map(|i| at[i]))
    }
    #[inline(always)]
    fn dot(self, o: F) -> F {
        self * o
    }
    #[inline(always)]
    fn or(self, m: Mask, a: F) -> F {
        F::or(self, m, a)
    }
}

/// The angular quantities of a dimension (`V` in 3D, the number about `z` in 2D) with
/// the elastic couple increment of four pairs of unit normals `N`, N m
/// (`update::couple_increment`).
pub(super) trait CoupleLane<N>: Lane {
    /// Bending stiffness `kb` across `n`, torsion stiffness `kt` on the twist about it,
    /// for the relative rotations `dphi`, rad.
    fn couple_increment(n: N, dphi: Self, kb: F, kt: F) -> Self;
}

impl CoupleLane<V> for V {
    /// The twist is the part of `dphi` along `n`.
    #[inline(always)]
    fn couple_increment(n: V, dphi: V, kb: F, kt: F) -> V {
        let twist = n * dphi.dot(n);
        (dphi - twist) * kb + twist * kt
    }
}

impl CoupleLane<V2> for F {
    /// With `D2`'s zero twist: a rotation about `z` is all bending.
    #[inline(always)]
    fn couple_increment(_n: V2, dphi: F, kb: F, kt: F) -> F {
        let twist = F::splat(0.0);
        (dphi - twist) * kb + twist * kt
    }
}

/// The four values `at[k..k + 4]` (one bounds check for the four).
#[inline(always)]
pub(super) fn four<T: Copy>(at: &[T], k: usize) -> [T; W] {
    at[k..k + W].try_into().expect("four values")
}

/// The four entries `at[k..k + 4]`, to write (one bounds check for the four).
#[inline(always)]
pub(super) fn four_mut<T>(at: &mut [T], k: usize) -> &mut [T; W] {
    (&mut at[k..k + W]).try_into().expect("four values")
}

/// The automata `i` and `j` of the four pairs `k0..k0 + 4` of `ij`.
#[inline(always)]
pub(super) fn pair_ends(ij: &[[u32; 2]], k0: usize) -> ([usize; W], [usize; W]) {
    let pair = four(ij, k0);
    (pair.map(|p| p[0] as usize), pair.map(|p| p[1] as usize))
}

/// The automata `ends` (all below `n`, as every pair's ends are) bounded by `n - 1`, so
/// that the compiler knows them in bounds of the arrays of `n` automata: at most one
/// check per end remains, not one per array read (`n > 0`).
#[inline(always)]
pub(super) fn within(ends: [usize; W], n: usize) -> [usize; W] {
    debug_assert!(ends.iter().all(|&a| a < n), "pair ends beyond {n} automata");
    ends.map(|a| a.min(n - 1))
}

/// The split constants of the automata `ends`, each of the material `material[a]`: with
/// `ONE` (a scene of a single material, `consts.len() == 1`) the one set, without a
/// lookup per end. A scene of one material is the common case; without the lookups the
/// normal update takes 0.71-0.73 of its time and an elastic step 0.94-0.97 (alternated
/// steps of one process, 3D FCC, 1e3 to 1e6 automata; docs/performance.md).
#[inline(always)]
pub(super) fn end_constants<'a, const ONE: bool>(
    consts: &'a [SplitConstants],
    material: &[u16],
    ends: [usize; W],
) -> [&'a SplitConstants; W] {
    if ONE {
        [&consts[0]; W]
    } else {
        ends.map(|a| &consts[material[a] as usize])
    }
}

/// The constants of the classes `class` of four pairs, read as vectors: one broadcast per
/// field when the four share a class (most groups in a lattice block), else four reads.
/// The normal update reads four fields of its pairs' classes; with the broadcasts it takes
/// 0.87-0.93 of its time (3D FCC, 1e3 to 1e5 automata, alternated steps of one process).
/// The kinematics and the plastic re-split, whose arithmetic is larger, gained nothing
/// measurable (0.98-1.03), so they read the four rows.
#[derive(Clone, Copy)]
pub(super) struct ClassLanes<'a> {
    rows: [&'a PairConstants; W],
    same: bool,
}

impl<'a> ClassLanes<'a> {
    /// The rows of `class` in `rows`.
    #[inline(always)]
    pub(super) fn of(rows: &'a [PairConstants], class: [u32; W]) -> Self {
        let same = class.iter().all(|&c| c == class[0]);
        ClassLanes {
            rows: if same {
                [&rows[class[0] as usize]; W]
            } else {
                class.map(|k| &rows[k as usize])
            },
            same,
        }
    }

    /// The field `f` of the four rows.
    #[inline(always)]
    pub(super) fn get(&self, f: impl Fn(&PairConstants) -> Real) -> F {
        if self.same {
            F::splat(f(self.rows[0]))
        } else {
            F::new(self.rows.map(f))
        }
    }
}

/// Whether the processor has AVX2 (detected once, then cached by the standard library).
#[inline]
pub(super) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// Whether the processor has AVX2, AVX-512F and AVX-512VL (the wide build of the
/// four-pair kernels, [`super::avx2_kernel`]).
#[inline]
pub(super) fn has_avx512vl() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
        && std::arch::is_x86_feature_detected!("avx512f")
        && std::arch::is_x86_feature_detected!("avx512vl")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `V::load` and `V::store` on four vectors of distinct values; `V::gather` of
    /// them in reverse order.
    #[target_feature(enable = "avx2")]
    fn load_then_store(
        at: &[[Real; 3]],
        out: &mut [[Real; 3]],
    ) -> ([[Real; W]; 3], [[Real; W]; 3]) {
        let v = V::load(at);
        v.store(out);
        let g = V::gather(at, [3, 2, 1, 0]);
        (
            [v.x.lanes(), v.y.lanes(), v.z.lanes()],
            [g.x.lanes(), g.y.lanes(), g.z.lanes()],
        )
    }

    /// [`load_then_store`] for 2-vectors.
    #[target_feature(enable = "avx2")]
    fn load_then_store_2(
        at: &[[Real; 2]],
        out: &mut [[Real; 2]],
    ) -> ([[Real; W]; 2], [[Real; W]; 2]) {
        let v = V2::load(at);
        v.store(out);
        let g = V2::gather(at, [3, 2, 1, 0]);
        ([v.x.lanes(), v.y.lanes()], [g.x.lanes(), g.y.lanes()])
    }

    #[test]
    fn load_gather_and_store_move_the_right_2_vectors() {
        if !has_avx2() {
            return;
        }
        let at: Vec<[Real; 2]> = (0..5)
            .map(|l| [10.0 * l as Real, 10.0 * l as Real + 1.0])
            .collect();
        let mut out = vec![[-1.0; 2]; 5];
        // SAFETY: the processor has AVX2.
        let (lanes, gathered) = unsafe { load_then_store_2(&at, &mut out) };
        for c in 0..2 {
            let want: [Real; W] = std::array::from_fn(|l| at[l][c]);
            assert_eq!(lanes[c], want, "component {c}");
            let want: [Real; W] = std::array::from_fn(|l| at[3 - l][c]);
            assert_eq!(gathered[c], want, "gathered component {c}");
        }
        assert_eq!(out[..W], at[..W]);
        assert_eq!(
            out[W], [-1.0; 2],
            "nothing past the four vectors is written"
        );
    }

    #[test]
    fn load_gather_and_store_move_the_right_values() {
        if !has_avx2() {
            return;
        }
        let at: Vec<[Real; 3]> = (0..5)
            .map(|l| {
                [
                    10.0 * l as Real,
                    10.0 * l as Real + 1.0,
                    10.0 * l as Real + 2.0,
                ]
            })
            .collect();
        let mut out = vec![[-1.0; 3]; 5];
        // SAFETY: the processor has AVX2.
        let (lanes, gathered) = unsafe { load_then_store(&at, &mut out) };
        for c in 0..3 {
            let want: [Real; W] = std::array::from_fn(|l| at[l][c]);
            assert_eq!(lanes[c], want, "component {c}");
            let want: [Real; W] = std::array::from_fn(|l| at[3 - l][c]);
            assert_eq!(gathered[c], want, "gathered component {c}");
        }
        assert_eq!(out[..W], at[..W]);
        assert_eq!(
            out[W], [-1.0; 3],
            "nothing past the four vectors is written"
        );
    }
}
