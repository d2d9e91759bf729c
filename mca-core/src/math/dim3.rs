//! Three dimensions: 3-vectors for positions and angular quantities, [`Sym3`].

use super::{small_angle, Dim, Real, Sym3};
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// The three-dimensional marker.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct D3;

#[inline]
fn spread_bits_3(x: u32) -> u64 {
    let mut v = (x as u64) & 0x1F_FFFF;
    v = (v | (v << 32)) & 0x1F00_0000_FFFF;
    v = (v | (v << 16)) & 0x1F_0000_FF00_00FF;
    v = (v | (v << 8)) & 0x100F_00F0_0F00_F00F;
    v = (v | (v << 4)) & 0x10C3_0C30_C30C_30C3;
    v = (v | (v << 2)) & 0x1249_2492_4924_9249;
    v
}

/// Rodrigues: the smallest rotation taking unit `a` to unit `b`, applied to `v`.
#[inline]
fn tilt3(v: &Vector3<Real>, a: &Vector3<Real>, b: &Vector3<Real>) -> Vector3<Real> {
    let k = a.cross(b);
    let c = a.dot(b);
    if c <= -1.0 + 1e-12 {
        // Antiparallel normals never occur within one step; fall back to a reflection
        // that keeps the tangential plane.
        return -*v;
    }
    v * c + k.cross(v) + k * (k.dot(v) / (1.0 + c))
}

/// Rodrigues rotation of `v` about the unit axis `n` by `angle`.
#[inline]
fn twirl3(v: &Vector3<Real>, n: &Vector3<Real>, angle: Real) -> Vector3<Real> {
    if angle == 0.0 {
        return *v;
    }
    let (s, c) = small_angle::sin_cos(angle);
    rodrigues(v, n, s, c)
}

/// Rotation of `v` about the unit axis `n` by the angle of sine `s` and cosine `c`.
#[inline(always)]
fn rodrigues(v: &Vector3<Real>, n: &Vector3<Real>, s: Real, c: Real) -> Vector3<Real> {
    v * c + n.cross(v) * s + n * (n.dot(v) * (1.0 - c))
}

// `Vector3<f64>` is `#[repr(C)]` over `#[repr(transparent)]` `[[f64; 3]; 1]`, so a
// slice of them is a slice of `[f64; 3]`.
const _: () = assert!(
    size_of::<Vector3<Real>>() == size_of::<[Real; 3]>()
        && align_of::<Vector3<Real>>() == align_of::<[Real; 3]>()
);

#[inline]
fn flat(v: &[Vector3<Real>]) -> &[[Real; 3]] {
    // SAFETY: same size, alignment and layout (asserted above); the borrow is kept.
    unsafe { std::slice::from_raw_parts(v.as_ptr().cast(), v.len()) }
}

#[inline]
fn flat_mut(v: &mut [Vector3<Real>]) -> &mut [[Real; 3]] {
    // SAFETY: as in `flat`; the exclusive borrow is kept.
    unsafe { std::slice::from_raw_parts_mut(v.as_mut_ptr().cast(), v.len()) }
}

impl Dim for D3 {
    const N: usize = 3;
    const NAME: &'static str = "3d";
    type Vector = Vector3<Real>;
    type AngVector = Vector3<Real>;
    type Sym = Sym3;
    type Rotation = Matrix3<Real>;

    #[inline]
    fn vector(c: &[Real]) -> Self::Vector {
        Vector3::new(c[0], c[1], c[2])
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
    fn cross(a: &Self::Vector, b: &Self::Vector) -> Self::AngVector {
        a.cross(b)
    }
    #[inline]
    fn ang_cross(w: &Self::AngVector, r: &Self::Vector) -> Self::Vector {
        w.cross(r)
    }
    #[inline]
    fn ang_along(w: &Self::AngVector, n: &Self::Vector) -> Real {
        w.dot(n)
    }
    #[inline]
    fn ang_from_axis(n: &Self::Vector, s: Real) -> Self::AngVector {
        n * s
    }
    #[inline]
    fn sym_dyad(a: &Self::Vector, b: &Self::Vector) -> Sym3 {
        Sym3::new(
            a.x * b.x,
            a.y * b.y,
            a.z * b.z,
            0.5 * (a.x * b.y + a.y * b.x),
            0.5 * (a.y * b.z + a.z * b.y),
            0.5 * (a.x * b.z + a.z * b.x),
        )
    }
    #[inline]
    fn sym_mul(s: &Sym3, n: &Self::Vector) -> Self::Vector {
        let [xx, yy, zz, xy, yz, xz] = s.c;
        Vector3::new(
            xx * n.x + xy * n.y + xz * n.z,
            xy * n.x + yy * n.y + yz * n.z,
            xz * n.x + yz * n.y + zz * n.z,
        )
    }
    #[inline]
    fn tilt(v: &Self::Vector, n_old: &Self::Vector, n_new: &Self::Vector) -> Self::Vector {
        tilt3(v, n_old, n_new)
    }
    #[inline]
    fn tilt_ang(w: &Self::AngVector, n_old: &Self::Vector, n_new: &Self::Vector) -> Self::Vector {
        tilt3(w, n_old, n_new)
    }
    #[inline]
    fn twirl(v: &Self::Vector, n: &Self::Vector, angle: Real) -> Self::Vector {
        twirl3(v, n, angle)
    }
    #[inline]
    fn twirl_ang(w: &Self::AngVector, n: &Self::Vector, angle: Real) -> Self::AngVector {
        twirl3(w, n, angle)
    }
    #[inline]
    fn twirl_both(
        v: &Self::Vector,
        w: &Self::AngVector,
        n: &Self::Vector,
        angle: Real,
    ) -> (Self::Vector, Self::AngVector) {
        if angle == 0.0 {
            return (*v, *w);
        }
        let (s, c) = small_angle::sin_cos(angle);
        (rodrigues(v, n, s, c), rodrigues(w, n, s, c))
    }
    #[inline]
    fn xyz(v: &[Self::Vector]) -> Option<&[[Real; 3]]> {
        Some(flat(v))
    }
    #[inline]
    fn xyz_mut(v: &mut [Self::Vector]) -> Option<&mut [[Real; 3]]> {
        Some(flat_mut(v))
    }
    #[inline]
    fn ang_xyz(w: &[Self::AngVector]) -> Option<&[[Real; 3]]> {
        Some(flat(w))
    }
    #[inline]
    fn ang_xyz_mut(w: &mut [Self::AngVector]) -> Option<&mut [[Real; 3]]> {
        Some(flat_mut(w))
    }
    fn rotation_identity() -> Self::Rotation {
        Matrix3::identity()
    }
    fn rotation_from_degrees(angles: &[Real]) -> Option<Self::Rotation> {
        match angles {
            [] => Some(Matrix3::identity()),
            [z, y, x] => {
                let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), z.to_radians());
                let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), y.to_radians());
                let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), x.to_radians());
                Some((rz * ry * rx).into_inner())
            }
            _ => None,
        }
    }
    fn rotation_about(w: &Self::AngVector, angle: Real) -> Self::Rotation {
        match Unit::try_new(*w, 1e-300) {
            Some(axis) => Rotation3::from_axis_angle(&axis, angle).into_inner(),
            None => Matrix3::identity(),
        }
    }
    #[inline]
    fn rotate(r: &Self::Rotation, v: &Self::Vector) -> Self::Vector {
        r * v
    }
    #[inline]
    fn rotate_ang(r: &Self::Rotation, w: &Self::AngVector) -> Self::AngVector {
        r * w
    }
    fn rotate_sym(r: &Self::Rotation, s: &Sym3) -> Sym3 {
        let m = Matrix3::from_fn(|a, b| s.get(a, b));
        let q = r * m * r.transpose();
        Sym3::new(
            q[(0, 0)],
            q[(1, 1)],
            q[(2, 2)],
            0.5 * (q[(0, 1)] + q[(1, 0)]),
            0.5 * (q[(1, 2)] + q[(2, 1)]),
            0.5 * (q[(0, 2)] + q[(2, 0)]),
        )
    }
    fn morton(cell: &[u32]) -> u64 {
        spread_bits_3(cell[0]) | (spread_bits_3(cell[1]) << 1) | (spread_bits_3(cell[2]) << 2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tilt_maps_normal_and_keeps_tangency() {
        let a = Vector3::new(1.0, 0.0, 0.0);
        let b = Vector3::new(0.6, 0.0, 0.8);
        assert!((D3::tilt(&a, &a, &b) - b).norm() < 1e-15);
        let t = Vector3::new(0.0, 0.3, 0.1);
        let tt = D3::tilt(&t, &a, &b);
        assert!(tt.dot(&b).abs() < 1e-15);
        assert!((tt.norm() - t.norm()).abs() < 1e-15);
    }

    #[test]
    fn twirl_both_matches_the_single_twirls() {
        let n = Vector3::new(0.6, 0.0, 0.8);
        let v = Vector3::new(0.3, -1.2, 0.7);
        let w = Vector3::new(-2.0, 0.5, 0.1);
        for angle in [0.0, 1e-7, -0.3, 2.0] {
            let (a, b) = D3::twirl_both(&v, &w, &n, angle);
            assert_eq!(a, D3::twirl(&v, &n, angle));
            assert_eq!(b, D3::twirl_ang(&w, &n, angle));
        }
    }

    #[test]
    fn twirl_is_rotation_about_axis() {
        let n = Vector3::new(0.0, 0.0, 1.0);
        let v = Vector3::new(1.0, 0.0, 0.0);
        let r = D3::twirl(&v, &n, core::f64::consts::FRAC_PI_2);
        assert!((r - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn rotate_sym_matches_matrix_product() {
        let r = D3::rotation_from_degrees(&[30.0, 20.0, 10.0]).unwrap();
        assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-14);
        let s = Sym3::new(1.0, 2.0, 3.0, 0.5, -0.25, 0.125);
        let q = D3::rotate_sym(&r, &s);
        assert!((q.trace() - s.trace()).abs() < 1e-14);
        assert!((q.von_mises() - s.von_mises()).abs() < 1e-13);
    }

    #[test]
    fn morton_interleaves() {
        assert_eq!(D3::morton(&[1, 0, 0]), 1);
        assert_eq!(D3::morton(&[0, 1, 0]), 2);
        assert_eq!(D3::morton(&[0, 0, 1]), 4);
        assert_eq!(D3::morton(&[1, 1, 1]), 7);
        assert_eq!(D3::morton(&[2, 0, 0]), 8);
    }
}
