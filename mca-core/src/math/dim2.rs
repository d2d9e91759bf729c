//! Two dimensions: in-plane vectors, angular quantities about `z`, [`Sym2`] with `zz`.

use super::{Dim, Real, Sym2};
use nalgebra::{Matrix2, Vector2};

/// The two-dimensional marker (plane strain or plane stress, thickness `h`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct D2;

#[inline]
fn spread_bits_2(x: u32) -> u64 {
    let mut v = x as u64;
    v = (v | (v << 16)) & 0x0000_FFFF_0000_FFFF;
    v = (v | (v << 8)) & 0x00FF_00FF_00FF_00FF;
    v = (v | (v << 4)) & 0x0F0F_0F0F_0F0F_0F0F;
    v = (v | (v << 2)) & 0x3333_3333_3333_3333;
    v = (v | (v << 1)) & 0x5555_5555_5555_5555;
    v
}

// `Vector2<f64>` is `#[repr(C)]` over `#[repr(transparent)]` `[[f64; 2]; 1]`, so a
// slice of them is a slice of `[f64; 2]`.
const _: () = assert!(
    size_of::<Vector2<Real>>() == size_of::<[Real; 2]>()
        && align_of::<Vector2<Real>>() == align_of::<[Real; 2]>()
);

impl Dim for D2 {
    const N: usize = 2;
    const NAME: &'static str = "2d";
    type Vector = Vector2<Real>;
    type AngVector = Real;
    type Sym = Sym2;
    type Rotation = Matrix2<Real>;

    #[inline]
    fn vector(c: &[Real]) -> Self::Vector {
        Vector2::new(c[0], c[1])
    }
    #[inline]
    fn component(v: &Self::Vector, k: usize) -> Real {
        v[k]
    }
    #[inline]
    fn set_component(v: &mut Self::Vector, k: usize, value: Real) {
        v[k] = value;
    }
    #[inline]
    fn cross(a: &Self::Vector, b: &Self::Vector) -> Real {
        a.x * b.y - a.y * b.x
    }
    #[inline]
    fn ang_cross(w: &Real, r: &Self::Vector) -> Self::Vector {
        Vector2::new(-w * r.y, w * r.x)
    }
    #[inline]
    fn ang_along(_w: &Real, _n: &Self::Vector) -> Real {
        0.0
    }
    #[inline]
    fn ang_from_axis(_n: &Self::Vector, _s: Real) -> Real {
        0.0
    }
    #[inline]
    fn sym_dyad(a: &Self::Vector, b: &Self::Vector) -> Sym2 {
        Sym2::new(a.x * b.x, a.y * b.y, 0.0, 0.5 * (a.x * b.y + a.y * b.x))
    }
    #[inline]
    fn sym_mul(s: &Sym2, n: &Self::Vector) -> Self::Vector {
        Vector2::new(s.c[0] * n.x + s.c[3] * n.y, s.c[3] * n.x + s.c[1] * n.y)
    }
    #[inline]
    fn tilt(v: &Self::Vector, n_old: &Self::Vector, n_new: &Self::Vector) -> Self::Vector {
        let c = n_old.dot(n_new);
        let s = Self::cross(n_old, n_new);
        Vector2::new(c * v.x - s * v.y, s * v.x + c * v.y)
    }
    #[inline]
    fn tilt_ang(w: &Real, _n_old: &Self::Vector, _n_new: &Self::Vector) -> Real {
        *w
    }
    #[inline]
    fn twirl(v: &Self::Vector, _n: &Self::Vector, _angle: Real) -> Self::Vector {
        *v
    }
    #[inline]
    fn twirl_ang(w: &Real, _n: &Self::Vector, _angle: Real) -> Real {
        *w
    }
    #[inline]
    fn xy(v: &[Self::Vector]) -> Option<&[[Real; 2]]> {
        // SAFETY: same size, alignment and layout (asserted above); the borrow is kept.
        Some(unsafe { std::slice::from_raw_parts(v.as_ptr().cast(), v.len()) })
    }
    #[inline]
    fn xy_mut(v: &mut [Self::Vector]) -> Option<&mut [[Real; 2]]> {
        // SAFETY: as in `xy`; the exclusive borrow is kept.
        Some(unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast(), v.len()) })
    }
    #[inline]
    fn ang_z(w: &[Real]) -> Option<&[Real]> {
        Some(w)
    }
    #[inline]
    fn ang_z_mut(w: &mut [Real]) -> Option<&mut [Real]> {
        Some(w)
    }
    fn rotation_identity() -> Self::Rotation {
        Matrix2::identity()
    }
    fn rotation_from_degrees(angles: &[Real]) -> Option<Self::Rotation> {
        match angles {
            [] => Some(Matrix2::identity()),
            [t] => Some(Self::rotation_about(&1.0, t.to_radians())),
            _ => None,
        }
    }
    fn rotation_about(_w: &Real, angle: Real) -> Self::Rotation {
        let (s, c) = angle.sin_cos();
        Matrix2::new(c, -s, s, c)
    }
    #[inline]
    fn rotate(r: &Self::Rotation, v: &Self::Vector) -> Self::Vector {
        r * v
    }
    #[inline]
    fn rotate_ang(_r: &Self::Rotation, w: &Real) -> Real {
        *w
    }
    fn rotate_sym(r: &Self::Rotation, s: &Sym2) -> Sym2 {
        let m = Matrix2::new(s.c[0], s.c[3], s.c[3], s.c[1]);
        let q = r * m * r.transpose();
        Sym2::new(q[(0, 0)], q[(1, 1)], s.c[2], 0.5 * (q[(0, 1)] + q[(1, 0)]))
    }
    fn morton(cell: &[u32]) -> u64 {
        spread_bits_2(cell[0]) | (spread_bits_2(cell[1]) << 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tilt_maps_normal_onto_normal() {
        let a = Vector2::new(1.0, 0.0);
        let b = Vector2::new(0.6, 0.8);
        let t = D2::tilt(&a, &a, &b);
        assert!((t - b).norm() < 1e-15);
        let perp = Vector2::new(0.0, 1.0);
        let tp = D2::tilt(&perp, &a, &b);
        assert!(tp.dot(&b).abs() < 1e-15);
    }

    #[test]
    fn cross_products_agree() {
        let w = 2.0;
        let r = Vector2::new(0.3, -0.7);
        let v = D2::ang_cross(&w, &r);
        // r x (w x r) = w |r|^2 about z
        assert!((D2::cross(&r, &v) - w * r.norm_squared()).abs() < 1e-15);
    }

    #[test]
    fn morton_interleaves() {
        assert_eq!(D2::morton(&[1, 0]), 1);
        assert_eq!(D2::morton(&[0, 1]), 2);
        assert_eq!(D2::morton(&[3, 3]), 15);
    }
}
