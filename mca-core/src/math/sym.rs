//! Symmetric second-order tensors and their invariants.
//!
//! [`Sym3`] is the full 3D tensor; [`Sym2`] is the 2D tensor that keeps the
//! out-of-plane normal component `zz` (plane strain has `sigma_zz != 0`, and a von Mises
//! check without it is wrong). Every invariant is written once, on [`Sym3`], and reached
//! from any [`SymTensor`] through [`SymTensor::to_sym3`].

use super::Real;
use core::fmt::Debug;
use core::ops::{Add, AddAssign, Mul, Sub, SubAssign};
use serde::{Deserialize, Serialize};

/// Symmetric tensor of a dimension's storage.
pub trait SymTensor:
    Copy
    + Clone
    + Default
    + Debug
    + PartialEq
    + Send
    + Sync
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Real, Output = Self>
    + AddAssign
    + SubAssign
    + 'static
{
    /// The zero tensor.
    fn zero() -> Self {
        Self::default()
    }
    /// `s I` including the `zz` component.
    fn isotropic(s: Real) -> Self;
    /// The 3D tensor (2D: `xz = yz = 0`).
    fn to_sym3(&self) -> Sym3;
    /// Back from 3D (2D: drops `xz`, `yz`).
    fn from_sym3(s: &Sym3) -> Self;
    /// Trace over the kinematic dimensions (`xx + yy` in 2D).
    fn kinematic_trace(&self) -> Real;
    /// The `zz` component.
    fn zz(&self) -> Real;
    /// Sets the `zz` component.
    fn set_zz(&mut self, v: Real);

    /// Full 3D trace.
    #[inline]
    fn trace(&self) -> Real {
        self.to_sym3().trace()
    }
    /// 3D mean `tr / 3` (the mean stress; tension positive).
    #[inline]
    fn mean(&self) -> Real {
        self.to_sym3().mean()
    }
    /// 3D deviator `s - mean I`.
    #[inline]
    fn deviator(&self) -> Self {
        Self::from_sym3(&self.to_sym3().deviator())
    }
    /// Second invariant of the 3D deviator, `J2 = s:s / 2`.
    #[inline]
    fn j2(&self) -> Real {
        self.to_sym3().j2()
    }
    /// Von Mises equivalent (stress intensity) `sqrt(3 J2)`.
    #[inline]
    fn von_mises(&self) -> Real {
        self.to_sym3().von_mises()
    }
    /// Principal values, largest first.
    #[inline]
    fn principal(&self) -> [Real; 3] {
        self.to_sym3().principal()
    }
    /// Frobenius norm `sqrt(s:s)`.
    #[inline]
    fn norm(&self) -> Real {
        self.to_sym3().norm()
    }
    /// True when every component is finite.
    #[inline]
    fn is_finite(&self) -> bool {
        self.to_sym3().c.iter().all(|c| c.is_finite())
    }
}

/// Symmetric 3x3 tensor, components `[xx, yy, zz, xy, yz, xz]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sym3 {
    /// `[xx, yy, zz, xy, yz, xz]`.
    pub c: [Real; 6],
}

/// Symmetric 2D tensor with the out-of-plane normal, components `[xx, yy, zz, xy]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sym2 {
    /// `[xx, yy, zz, xy]`.
    pub c: [Real; 4],
}

impl Sym3 {
    /// From components `xx, yy, zz, xy, yz, xz`.
    pub const fn new(xx: Real, yy: Real, zz: Real, xy: Real, yz: Real, xz: Real) -> Self {
        Sym3 {
            c: [xx, yy, zz, xy, yz, xz],
        }
    }
    /// Component `(a, b)`, `a, b` in `0..3`.
    #[inline]
    pub fn get(&self, a: usize, b: usize) -> Real {
        const IDX: [[usize; 3]; 3] = [[0, 3, 5], [3, 1, 4], [5, 4, 2]];
        self.c[IDX[a][b]]
    }
    /// Trace.
    #[inline]
    pub fn trace(&self) -> Real {
        self.c[0] + self.c[1] + self.c[2]
    }
    /// Mean `tr / 3`.
    #[inline]
    pub fn mean(&self) -> Real {
        self.trace() / 3.0
    }
    /// Deviator.
    #[inline]
    pub fn deviator(&self) -> Sym3 {
        let m = self.mean();
        let mut d = *self;
        d.c[0] -= m;
        d.c[1] -= m;
        d.c[2] -= m;
        d
    }
    /// Double contraction `a : b`.
    #[inline]
    pub fn ddot(&self, o: &Sym3) -> Real {
        let a = &self.c;
        let b = &o.c;
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2.0 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
    }
    /// Frobenius norm.
    #[inline]
    pub fn norm(&self) -> Real {
        self.ddot(self).sqrt()
    }
    /// `J2 = s:s/2` of the deviator `s`.
    #[inline]
    pub fn j2(&self) -> Real {
        let s = self.deviator();
        0.5 * s.ddot(&s)
    }
    /// `J3 = det s` of the deviator.
    pub fn j3(&self) -> Real {
        self.deviator().det()
    }
    /// Determinant.
    pub fn det(&self) -> Real {
        let [xx, yy, zz, xy, yz, xz] = self.c;
        xx * (yy * zz - yz * yz) - xy * (xy * zz - yz * xz) + xz * (xy * yz - yy * xz)
    }
    /// Von Mises equivalent `sqrt(3 J2)`.
    #[inline]
    pub fn von_mises(&self) -> Real {
        (3.0 * self.j2()).max(0.0).sqrt()
    }
    /// Principal values, largest first (symmetric QR iteration; robust for repeated
    /// values, where the closed Lode-angle form loses half the digits).
    pub fn principal(&self) -> [Real; 3] {
        let m = nalgebra::Matrix3::from_fn(|a, b| self.get(a, b));
        let e = m.symmetric_eigenvalues();
        let mut v = [e[0], e[1], e[2]];
        v.sort_by(|a, b| b.partial_cmp(a).unwrap_or(core::cmp::Ordering::Equal));
        v
    }
}

macro_rules! sym_ops {
    ($t:ty, $n:expr) => {
        impl Add for $t {
            type Output = $t;
            #[inline]
            fn add(mut self, o: $t) -> $t {
                for k in 0..$n {
                    self.c[k] += o.c[k];
                }
                self
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(mut self, o: $t) -> $t {
                for k in 0..$n {
                    self.c[k] -= o.c[k];
                }
                self
            }
        }
        impl Mul<Real> for $t {
            type Output = $t;
            #[inline]
            fn mul(mut self, s: Real) -> $t {
                for k in 0..$n {
                    self.c[k] *= s;
                }
                self
            }
        }
        impl AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                for k in 0..$n {
                    self.c[k] += o.c[k];
                }
            }
        }
        impl SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                for k in 0..$n {
                    self.c[k] -= o.c[k];
                }
            }
        }
    };
}
sym_ops!(Sym3, 6);
sym_ops!(Sym2, 4);

impl SymTensor for Sym3 {
    #[inline]
    fn isotropic(s: Real) -> Self {
        Sym3::new(s, s, s, 0.0, 0.0, 0.0)
    }
    #[inline]
    fn to_sym3(&self) -> Sym3 {
        *self
    }
    #[inline]
    fn from_sym3(s: &Sym3) -> Self {
        *s
    }
    #[inline]
    fn kinematic_trace(&self) -> Real {
        self.trace()
    }
    #[inline]
    fn zz(&self) -> Real {
        self.c[2]
    }
    #[inline]
    fn set_zz(&mut self, v: Real) {
        self.c[2] = v;
    }
}

impl Sym2 {
    /// From components `xx, yy, zz, xy`.
    pub const fn new(xx: Real, yy: Real, zz: Real, xy: Real) -> Self {
        Sym2 {
            c: [xx, yy, zz, xy],
        }
    }
}

impl SymTensor for Sym2 {
    #[inline]
    fn isotropic(s: Real) -> Self {
        Sym2::new(s, s, s, 0.0)
    }
    #[inline]
    fn to_sym3(&self) -> Sym3 {
        Sym3::new(self.c[0], self.c[1], self.c[2], self.c[3], 0.0, 0.0)
    }
    #[inline]
    fn from_sym3(s: &Sym3) -> Self {
        Sym2::new(s.c[0], s.c[1], s.c[2], s.c[3])
    }
    #[inline]
    fn kinematic_trace(&self) -> Real {
        self.c[0] + self.c[1]
    }
    #[inline]
    fn zz(&self) -> Real {
        self.c[2]
    }
    #[inline]
    fn set_zz(&mut self, v: Real) {
        self.c[2] = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Real, b: Real) -> bool {
        (a - b).abs() <= 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn invariants_3d_by_hand() {
        // s = [[1,2,0],[2,3,0],[0,0,5]]: tr 9, mean 3, dev diag (-2,0,2), xy 2.
        let s = Sym3::new(1.0, 3.0, 5.0, 2.0, 0.0, 0.0);
        assert!(close(s.trace(), 9.0));
        assert!(close(s.mean(), 3.0));
        // J2 = 1/2 (4 + 0 + 4 + 2*4) = 8
        assert!(close(s.j2(), 8.0));
        assert!(close(s.von_mises(), 24f64.sqrt()));
        // eigenvalues of [[1,2],[2,3]] are 2 +- sqrt5, plus 5.
        let p = s.principal();
        assert!(close(p[0], 5.0), "{p:?}");
        assert!(close(p[1], 2.0 + 5f64.sqrt()), "{p:?}");
        assert!(close(p[2], 2.0 - 5f64.sqrt()), "{p:?}");
        assert!(close(s.det(), 5.0 * (3.0 - 4.0)));
    }

    #[test]
    fn uniaxial_and_shear_von_mises() {
        let u = Sym3::new(7.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(close(u.von_mises(), 7.0));
        let t = Sym3::new(0.0, 0.0, 0.0, 0.0, 0.0, 4.0);
        assert!(close(t.von_mises(), 4.0 * 3f64.sqrt()));
        let p = t.principal();
        assert!(
            close(p[0], 4.0) && close(p[1], 0.0) && close(p[2], -4.0),
            "{p:?}"
        );
        let h = Sym3::isotropic(-3.0);
        assert!(close(h.von_mises(), 0.0));
        assert_eq!(h.principal(), [-3.0, -3.0, -3.0]);
    }

    #[test]
    fn invariants_2d_by_hand() {
        // plane strain state: xx=100, yy=0, zz=30 (nu = 0.3), xy=0
        let s = Sym2::new(100.0, 0.0, 30.0, 0.0);
        assert!(close(s.kinematic_trace(), 100.0));
        assert!(close(s.mean(), 130.0 / 3.0));
        // J2 = 1/6 [(100-0)^2 + (0-30)^2 + (30-100)^2] = 1/6 (10000+900+4900)
        assert!(close(s.j2(), 15800.0 / 6.0));
        let d = s.deviator();
        assert!(close(d.trace(), 0.0));
        assert!(close(d.c[2], 30.0 - 130.0 / 3.0));
        let p = Sym2::new(1.0, 1.0, 0.0, 1.0).principal();
        assert!(
            close(p[0], 2.0) && close(p[1], 0.0) && close(p[2], 0.0),
            "{p:?}"
        );
    }
}
