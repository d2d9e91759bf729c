//! The pair kinematics of [`super::kinematics`] for 3D scenes, four pairs at a time.
//!
//! Each value goes through the same floating-point operations, in the same order, as in
//! the one-pair loop: sums and products are not reassociated and nothing is fused, and
//! the sine and cosine of the twirl are the library's, lane by lane. The results are
//! therefore the same bit for bit (tested); only the arithmetic of four pairs shares
//! AVX2 instructions. Processors without AVX2 (detected at run time) and other
//! architectures use the one-pair loop.

use super::pair_class::PairConstants;
use crate::math::Real;

/// Read-only inputs of the pass.
pub(super) struct Shared<'a> {
    /// Automaton positions, m.
    pub pos: &'a [[Real; 3]],
    /// Automaton velocities (mid-step), m/s.
    pub vel: &'a [[Real; 3]],
    /// Automaton spins (mid-step), rad/s.
    pub angvel: &'a [[Real; 3]],
    /// Automata of each pair.
    pub ij: &'a [[u32; 2]],
    /// Lever arm of side `i` of each pair, m.
    pub lever: &'a [Real],
    /// Constants class of each pair.
    pub class: &'a [u32],
    /// Constants of each class.
    pub rows: &'a [PairConstants],
    /// State of each pair ([`super::pair_state`]); empty without switching (all pairs
    /// stay as they are).
    pub state: &'a [u8],
    /// Time step, s.
    pub dt: Real,
}

/// The pair state of one chunk of pairs (all slices of the chunk's length; `gap`,
/// `dl` and `dphi` empty when the scene does not keep them).
pub(super) struct Chunk<'a> {
    /// Index of the chunk's first pair.
    pub base: usize,
    /// Shear specific force, Pa.
    pub tau: &'a mut [[Real; 3]],
    /// Couple, N m.
    pub couple: &'a mut [[Real; 3]],
    /// Unit normal.
    pub normal: &'a mut [[Real; 3]],
    /// Distance, m.
    pub dist: &'a mut [Real],
    /// Distance increment of the step, m.
    pub dr: &'a mut [Real],
    /// Whether each pair transmits force (set for unlinked pairs with switching).
    pub active: &'a mut [bool],
    /// Open gap of each unlinked pair, m (empty without switching).
    pub gap: &'a mut [Real],
    /// Sliding increment of the step, m (empty when not kept).
    pub dl: &'a mut [[Real; 3]],
    /// Relative rotation increment of the step, rad (empty when not kept).
    pub dphi: &'a mut [[Real; 3]],
}

/// Updates the leading multiple of four pairs of the chunk, adding their pair work to
/// `work` in pair order; returns how many pairs it updated (the caller does the rest).
pub(super) fn run(s: &Shared, c: &mut Chunk, work: &mut Real) -> usize {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the processor has AVX2 (just detected).
        return unsafe { avx2::run(s, c, work) };
    }
    let _ = (s, c, work);
    0
}

/// The AVX2 kernel.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{Chunk, Shared};
    use crate::math::Real;
    use crate::solver::kinematics::close_gap;
    use crate::solver::pair_class::PairConstants;
    use crate::solver::pair_state;
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    // Every function of this module that touches `F` runs inside `run`, that is only
    // on a processor with AVX2: the types below are not reachable from outside.

    /// Pairs per group.
    const W: usize = 4;

    /// One number of each of the four pairs.
    #[derive(Clone, Copy)]
    struct F(__m256d);

    /// One 3-vector of each of the four pairs, by component.
    #[derive(Clone, Copy)]
    struct V {
        x: F,
        y: F,
        z: F,
    }

    /// Per-lane flags (all bits set where true).
    #[derive(Clone, Copy)]
    struct Mask(__m256d);

    macro_rules! lanewise {
        ($tr:ident, $f:ident, $intr:ident) => {
            impl $tr for F {
                type Output = F;
                #[inline(always)]
                fn $f(self, o: F) -> F {
                    // SAFETY: only reached inside `run` (module invariant).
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
        fn splat(x: Real) -> F {
            // SAFETY: module invariant.
            F(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        fn new(a: [Real; W]) -> F {
            // SAFETY: module invariant; reads four values from an array.
            F(unsafe { _mm256_loadu_pd(a.as_ptr()) })
        }
        #[inline(always)]
        fn lanes(self) -> [Real; W] {
            let mut a = [0.0; W];
            // SAFETY: module invariant; writes four values to an array.
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        fn sqrt(self) -> F {
            // SAFETY: module invariant.
            F(unsafe { _mm256_sqrt_pd(self.0) })
        }
        /// Lanes where `self > o` (false for NaN, as the scalar comparison).
        #[inline(always)]
        fn gt(self, o: F) -> Mask {
            // SAFETY: module invariant.
            Mask(unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) })
        }
        /// Lanes where `self <= o` (false for NaN).
        #[inline(always)]
        fn le(self, o: F) -> Mask {
            // SAFETY: module invariant.
            Mask(unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, o.0) })
        }
        /// Lanes where `self != o` (true for NaN).
        #[inline(always)]
        fn ne(self, o: F) -> Mask {
            // SAFETY: module invariant.
            Mask(unsafe { _mm256_cmp_pd::<_CMP_NEQ_UQ>(self.0, o.0) })
        }
        /// `a` where `m`, else `self`.
        #[inline(always)]
        fn or(self, m: Mask, a: F) -> F {
            // SAFETY: module invariant.
            F(unsafe { _mm256_blendv_pd(self.0, a.0, m.0) })
        }
    }

    impl Mask {
        #[inline(always)]
        fn from_bools(b: [bool; W]) -> Mask {
            let m = b.map(|t| if t { -1i64 } else { 0 });
            // SAFETY: module invariant.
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
                // SAFETY: module invariant.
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
        fn dot(self, o: V) -> F {
            self.x * o.x + self.y * o.y + self.z * o.z
        }
        /// Euclidean norm, `sqrt(a . a)`.
        #[inline(always)]
        fn norm(self) -> F {
            self.dot(self).sqrt()
        }
        #[inline(always)]
        fn cross(self, o: V) -> V {
            V {
                x: self.y * o.z - self.z * o.y,
                y: self.z * o.x - self.x * o.z,
                z: self.x * o.y - self.y * o.x,
            }
        }
        /// `a` where `m`, else `self`.
        #[inline(always)]
        fn or(self, m: Mask, a: V) -> V {
            V {
                x: self.x.or(m, a.x),
                y: self.y.or(m, a.y),
                z: self.z.or(m, a.z),
            }
        }
        /// The vectors `at[idx[l]]`.
        #[inline(always)]
        fn gather(at: &[[Real; 3]], idx: [usize; W]) -> V {
            let v = idx.map(|i| at[i]);
            V {
                x: F::new(v.map(|a| a[0])),
                y: F::new(v.map(|a| a[1])),
                z: F::new(v.map(|a| a[2])),
            }
        }
        /// The vectors `at[0..W]`.
        #[inline(always)]
        fn load(at: &[[Real; 3]]) -> V {
            V::gather(at, [0, 1, 2, 3])
        }
        /// Writes the vectors to `at[0..W]`.
        #[inline(always)]
        fn store(self, at: &mut [[Real; 3]]) {
            let (x, y, z) = (self.x.lanes(), self.y.lanes(), self.z.lanes());
            for (l, v) in at[..W].iter_mut().enumerate() {
                *v = [x[l], y[l], z[l]];
            }
        }
    }

    /// The tilt of formulation 7.3 (`D3::tilt`): the smallest rotation taking the unit
    /// `a` onto the unit `b`, applied to `v`; `-v` for antiparallel normals.
    #[inline(always)]
    fn tilt(v: V, a: V, b: V) -> V {
        let k = a.cross(b);
        let c = a.dot(b);
        let turned = v * c + k.cross(v) + k * (k.dot(v) / (F::splat(1.0) + c));
        turned.or(c.le(F::splat(-1.0 + 1e-12)), -v)
    }

    /// Rodrigues rotation about the unit `n` by the angle of sine `s` and cosine `c`.
    #[inline(always)]
    fn rodrigues(v: V, n: V, s: F, c: F) -> V {
        v * c + n.cross(v) * s + n * (n.dot(v) * (F::splat(1.0) - c))
    }

    /// The groups of four pairs, with AVX2 (no fused multiply-add: Rust never contracts).
    #[target_feature(enable = "avx2")]
    pub(super) fn run(s: &Shared, c: &mut Chunk, work: &mut Real) -> usize {
        let n = c.tau.len() / W * W;
        for g in (0..n).step_by(W) {
            group(s, c, g, work);
        }
        n
    }

    /// The four pairs `g..g + 4` of the chunk, as the one-pair loop of
    /// `Solver::pair_kinematics`.
    #[inline(always)]
    fn group(s: &Shared, c: &mut Chunk, g: usize, work: &mut Real) {
        let dt = F::splat(s.dt);
        let k0 = c.base + g;
        let pair: [[u32; 2]; W] = std::array::from_fn(|l| s.ij[k0 + l]);
        let i: [usize; W] = pair.map(|p| p[0] as usize);
        let j: [usize; W] = pair.map(|p| p[1] as usize);
        let d = V::gather(s.pos, j) - V::gather(s.pos, i);
        let r = d.norm();
        let n = d * (F::splat(1.0) / r);
        let r_old = F::new(std::array::from_fn(|l| c.dist[g + l]));
        let qi = F::new(std::array::from_fn(|l| s.lever[k0 + l]));
        let qj = r_old - qi;
        let n_old = V::load(&c.normal[g..]);
        let mid = n_old + n;
        let n_mid = mid * (F::splat(1.0) / mid.norm());
        let (wi, wj) = (V::gather(s.angvel, i), V::gather(s.angvel, j));
        let spin = wi * qi + wj * qj;
        let w = (V::gather(s.vel, j) - V::gather(s.vel, i)) - spin.cross(n_mid);
        let dl = (w - n * n.dot(w)) * dt;
        let dphi = (wj - wi) * dt;
        let twirl = F::splat(0.5) * (wi + wj).dot(n) * dt;
        let tau_old = V::load(&c.tau[g..]);
        let tau_tilted = tilt(tau_old, n_old, n);
        let couple_tilted = tilt(V::load(&c.couple[g..]), n_old, n);
        // The twirl (`D3::twirl_both`): none for a zero angle.
        let angle = twirl.lanes();
        let mut sin = [0.0; W];
        let mut cos = [1.0; W];
        for l in 0..W {
            if angle[l] != 0.0 {
                (sin[l], cos[l]) = angle[l].sin_cos();
            }
        }
        let turns = twirl.ne(F::splat(0.0));
        let (sin, cos) = (F::new(sin), F::new(cos));
        let mut tau = tau_tilted.or(turns, rodrigues(tau_tilted, n, sin, cos));
        let couple = couple_tilted.or(turns, rodrigues(couple_tilted, n, sin, cos));
        let mag = tau_old.norm();
        tau = tau - n * n.dot(tau);
        let now = tau.norm();
        tau = tau.or(now.gt(F::splat(0.0)), tau * (mag / now));
        let mut dr = r - r_old;
        if !s.state.is_empty() {
            let mut d = dr.lanes();
            for (l, d) in d.iter_mut().enumerate() {
                if s.state[k0 + l] != pair_state::LINKED {
                    (*d, c.active[g + l]) = close_gap(&mut c.gap[g + l], *d);
                }
            }
            dr = F::new(d);
        }
        // Elastic shear and couple increments of the pairs that transmit force.
        let pc: [&PairConstants; W] = std::array::from_fn(|l| &s.rows[s.class[k0 + l] as usize]);
        let compliance = F::new(pc.map(|p| p.compliance));
        let kb = F::new(pc.map(|p| p.couple_stiffness[0]));
        let kt = F::new(pc.map(|p| p.couple_stiffness[1]));
        let area = F::new(pc.map(|p| p.area));
        let t_new = tau + dl * (F::splat(1.0) / compliance);
        let twist = n * dphi.dot(n);
        let m_new = couple + ((dphi - twist) * kb + twist * kt);
        let pair_work = area * ((tau + t_new).dot(dl) * F::splat(0.5))
            + (couple + m_new).dot(dphi) * F::splat(0.5);
        let on: [bool; W] = std::array::from_fn(|l| c.active[g + l]);
        let pair_work = pair_work.lanes();
        for l in 0..W {
            if on[l] {
                *work += pair_work[l];
            }
        }
        let active = Mask::from_bools(on);
        tau.or(active, t_new).store(&mut c.tau[g..]);
        couple.or(active, m_new).store(&mut c.couple[g..]);
        n.store(&mut c.normal[g..]);
        c.dist[g..g + W].copy_from_slice(&r.lanes());
        c.dr[g..g + W].copy_from_slice(&dr.lanes());
        if !c.dl.is_empty() {
            dl.store(&mut c.dl[g..]);
        }
        if !c.dphi.is_empty() {
            dphi.store(&mut c.dphi[g..]);
        }
    }
}
