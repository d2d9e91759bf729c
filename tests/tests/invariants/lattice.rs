//! Property tests of the lattice crate: coordination, consistency (C) and closure of
//! interior cells, pair-list form, volume against shape volume, rigid-motion invariance.
//!
//! Volume bound: each kept site owns its Voronoi cell of the infinite lattice; a point
//! of the union `U` of kept cells outside the shape `K` lies within the cell
//! circumradius `rho` of a site inside `K`, and a point of `K` outside `U` lies within
//! `rho` of a site outside `K`. Both lie in the shell of half-width `rho` about the
//! boundary, so `|N Omega - V| <= max(V(K + rho) - V, V - V(K - rho))`, about
//! `rho * area` (the "surface layer ~ area * d" estimate, with `rho <= 0.87 d`).

use mca_core::lattice::Lattice;
use mca_core::math::{Dim, Real, SymTensor, VectorSpace, D2, D3};
use mca_core::packing::Packing;
use mca_lattice::{Fcc, Hcp, Hexagonal, Sc, Shape, SpecimenBuilder, Square};
use nalgebra::{Vector2, Vector3};
use proptest::prelude::*;
use proptest::test_runner::TestCaseError;

const CASES: u32 = 32;

/// A 3D lattice of the given kind (0 sc, 1 fcc, 2 hcp) and its cell circumradius, m.
fn lattice_3d(kind: usize, d: Real) -> (Box<dyn Lattice<D3>>, Real) {
    match kind {
        0 => {
            let l = Sc::new(d).unwrap();
            let r = l.cell_circumradius();
            (Box::new(l), r)
        }
        1 => {
            let l = Fcc::new(d).unwrap();
            let r = l.cell_circumradius();
            (Box::new(l), r)
        }
        _ => {
            let l = Hcp::new(d).unwrap();
            let r = l.cell_circumradius();
            (Box::new(l), r)
        }
    }
}

/// A 2D lattice of the given kind (0 square, 1 hex) and its cell circumradius, m.
fn lattice_2d(kind: usize, d: Real, h: Real) -> (Box<dyn Lattice<D2>>, Real) {
    if kind == 0 {
        let l = Square::new(d, h).unwrap();
        let r = l.cell_circumradius();
        (Box::new(l), r)
    } else {
        let l = Hexagonal::new(d, h).unwrap();
        let r = l.cell_circumradius();
        (Box::new(l), r)
    }
}

/// Expected interior consistency tensor: `I` in 3D, in-plane `I` with `zz = 0` in 2D.
fn identity<D: Dim>() -> D::Sym {
    let mut i = D::Sym::isotropic(1.0);
    if D::N == 2 {
        i.set_zz(0.0);
    }
    i
}

/// Depth of `x` below the boundary of a box or ball given in its own frame (m).
fn depth<D: Dim>(shape: &Shape<D>, x: &D::Vector) -> Real {
    match shape {
        Shape::Box { lo, hi } => (0..D::N)
            .map(|k| {
                let c = D::component(x, k);
                (c - D::component(lo, k)).min(D::component(hi, k) - c)
            })
            .fold(Real::INFINITY, Real::min),
        Shape::Ball { centre, radius } => radius - (*x - *centre).norm(),
        _ => unreachable!("only boxes and balls are generated"),
    }
}

/// Bound on `|N Omega - V|` for a box or ball (m^N; multiply by `h` in 2D).
fn volume_bound<D: Dim>(shape: &Shape<D>, rho: Real) -> Real {
    let v = shape.volume().unwrap();
    let (outer, inner) = match shape {
        Shape::Box { lo, hi } => {
            let side = |k: usize| D::component(hi, k) - D::component(lo, k);
            (
                (0..D::N).map(|k| side(k) + 2.0 * rho).product::<Real>(),
                (0..D::N)
                    .map(|k| (side(k) - 2.0 * rho).max(0.0))
                    .product::<Real>(),
            )
        }
        Shape::Ball { radius, .. } => {
            let s = |r: Real| r.max(0.0).powi(D::N as i32) / radius.powi(D::N as i32);
            (v * s(radius + rho), v * s(radius - rho))
        }
        _ => unreachable!(),
    };
    (outer - v).max(v - inner)
}

/// Checks the pair list, coordination, (C), closure and the volume of one packing.
fn check_packing<D: Dim>(
    lattice: &dyn Lattice<D>,
    rho: Real,
    shape: &Shape<D>,
    p: &Packing<D>,
) -> Result<(), TestCaseError> {
    let d = lattice.spacing();
    let n = p.len();
    prop_assert!(n > 0);
    prop_assert_eq!(p.volumes.len(), n);
    prop_assert_eq!(p.materials.len(), n);
    // pair list: i < j < n, strictly increasing (i, j): no self pairs, no duplicates
    for q in &p.pairs {
        prop_assert!(q.i < q.j && (q.j as usize) < n, "pair ({}, {})", q.i, q.j);
        let r = (p.positions[q.j as usize] - p.positions[q.i as usize]).norm();
        prop_assert!((r - d).abs() <= 1e-6 * d);
        prop_assert_eq!(q.q0, [0.5 * d, 0.5 * d]);
        prop_assert_eq!(q.area, lattice.face_area());
    }
    for w in p.pairs.windows(2) {
        prop_assert!((w[0].i, w[0].j) < (w[1].i, w[1].j));
    }
    // coordination, consistency and closure
    let coord = p.coordination();
    let a = p.consistency();
    let mut sum_sn = vec![D::Vector::zero(); n];
    let mut sum_s = vec![0.0; n];
    for q in &p.pairs {
        let (i, j) = (q.i as usize, q.j as usize);
        let dx = p.positions[j] - p.positions[i];
        let nij = dx * (1.0 / dx.norm());
        sum_sn[i] += nij * q.area;
        sum_sn[j] -= nij * q.area;
        sum_s[i] += q.area;
        sum_s[j] += q.area;
    }
    let full = lattice.coordination();
    let want = identity::<D>();
    let mut interior = 0;
    let mut deep = 0;
    for i in 0..n {
        let c = coord[i] as usize;
        prop_assert!(c <= full, "coordination {c} > {full}");
        if depth(shape, &p.positions[i]) > d * (1.0 + 1e-6) {
            deep += 1;
            prop_assert_eq!(c, full, "deep automaton {} lacks neighbours", i);
        }
        if c == full {
            interior += 1;
            let err = (a[i] - want).norm();
            prop_assert!(err <= 1e-12, "A_{} = {:?} (error {:e})", i, a[i], err);
            let closure = sum_sn[i].norm();
            prop_assert!(closure <= 1e-12 * sum_s[i], "|sum S n| = {:e}", closure);
        }
    }
    prop_assert!(deep > 0, "no deep automaton: the specimen is too small");
    prop_assert!(interior >= deep);
    // volume
    let h = p.thickness;
    let total: Real = p.volumes.iter().sum();
    let v = shape.volume().unwrap() * h;
    let bound = volume_bound(shape, rho) * h;
    prop_assert!(
        (total - v).abs() <= bound,
        "N Omega = {total:e}, V = {v:e}, bound {bound:e}"
    );
    Ok(())
}

/// `perm[k']`: index in `a` of the point matching `b[k']` (already mapped back), within
/// `tol`; `None` unless the matching is one-to-one.
fn match_points<D: Dim>(a: &[D::Vector], b: &[D::Vector], tol: Real) -> Option<Vec<usize>> {
    if a.len() != b.len() {
        return None;
    }
    let mut idx: Vec<usize> = (0..a.len()).collect();
    idx.sort_by(|&i, &j| D::component(&a[i], 0).total_cmp(&D::component(&a[j], 0)));
    let xs: Vec<Real> = idx.iter().map(|&i| D::component(&a[i], 0)).collect();
    let mut used = vec![false; a.len()];
    let mut perm = Vec::with_capacity(b.len());
    for y in b {
        let y0 = D::component(y, 0);
        let start = xs.partition_point(|&x| x < y0 - tol);
        let hit = idx[start..]
            .iter()
            .take_while(|&&i| D::component(&a[i], 0) <= y0 + tol)
            .find(|&&i| !used[i] && (a[i] - *y).norm() <= tol)?;
        used[*hit] = true;
        perm.push(*hit);
    }
    Some(perm)
}

/// Inverse rotation `Q^T v` through the columns `Q e_k`.
fn rotate_back<D: Dim>(q: &D::Rotation, v: &D::Vector) -> D::Vector {
    let mut out = *v;
    for k in 0..D::N {
        let mut e = D::Vector::zero();
        D::set_component(&mut e, k, 1.0);
        D::set_component(&mut out, k, D::rotate(q, &e).dot(v));
    }
    out
}

/// `moved` is `base` moved by `x -> Q x + t`: same automata (matched by position),
/// volumes, materials, areas and pairs; pair vectors rotated by `Q`.
fn check_rigid_motion<D: Dim>(
    base: &Packing<D>,
    moved: &Packing<D>,
    q: &D::Rotation,
    t: &D::Vector,
) -> Result<(), TestCaseError> {
    let d = base.spacing;
    prop_assert_eq!(base.len(), moved.len());
    prop_assert_eq!(base.pairs.len(), moved.pairs.len());
    let back: Vec<D::Vector> = moved
        .positions
        .iter()
        .map(|x| rotate_back::<D>(q, &(*x - *t)))
        .collect();
    let perm = match_points::<D>(&base.positions, &back, 1e-9 * d);
    prop_assert!(
        perm.is_some(),
        "moved automata do not map onto the originals"
    );
    let perm = perm.unwrap();
    for (k, &i) in perm.iter().enumerate() {
        prop_assert_eq!(moved.volumes[k], base.volumes[i]);
        prop_assert_eq!(moved.materials[k], base.materials[i]);
    }
    let mut mapped: Vec<(u32, u32)> = moved
        .pairs
        .iter()
        .map(|p| {
            let (a, b) = (perm[p.i as usize] as u32, perm[p.j as usize] as u32);
            (a.min(b), a.max(b))
        })
        .collect();
    mapped.sort_unstable();
    let orig: Vec<(u32, u32)> = base.pairs.iter().map(|p| (p.i, p.j)).collect();
    prop_assert_eq!(mapped, orig);
    for (pm, pb) in moved.pairs.iter().zip(&base.pairs) {
        prop_assert_eq!(pm.area, pb.area);
        prop_assert_eq!(pm.q0, pb.q0);
        prop_assert_eq!(
            (pm.face_inertia, pm.face_polar),
            (pb.face_inertia, pb.face_polar)
        );
    }
    for p in &moved.pairs {
        let (i, j) = (perm[p.i as usize], perm[p.j as usize]);
        let rm = moved.positions[p.j as usize] - moved.positions[p.i as usize];
        let rb = D::rotate(q, &(base.positions[j] - base.positions[i]));
        prop_assert!((rm - rb).norm() <= 1e-9 * d, "pair vector not rotated");
    }
    Ok(())
}

/// Random box (`sides` in units of `d`) or ball (radius `sides[0] d`), near the origin.
fn shape_3d(ball: bool, d: Real, corner: [Real; 3], sides: [Real; 3]) -> Shape<D3> {
    let lo = Vector3::from(corner) * d;
    if ball {
        Shape::ball(lo, sides[0] * d)
    } else {
        Shape::cuboid(lo, lo + Vector3::from(sides) * d)
    }
}

fn shape_2d(ball: bool, d: Real, corner: [Real; 2], sides: [Real; 2]) -> Shape<D2> {
    let lo = Vector2::from(corner) * d;
    if ball {
        Shape::ball(lo, sides[0] * d)
    } else {
        Shape::cuboid(lo, lo + Vector2::from(sides) * d)
    }
}

fn angles_3d() -> impl Strategy<Value = [Real; 3]> {
    [-180.0..180.0f64, -90.0..90.0f64, -180.0..180.0f64]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(CASES))]

    #[test]
    fn lattice_3d_interior_and_volume(
        kind in 0usize..3,
        d in 1e-4..1e-2f64,
        ball in any::<bool>(),
        corner in [-5.0..5.0f64, -5.0..5.0f64, -5.0..5.0f64],
        sides in [4.0..9.0f64, 4.0..9.0f64, 4.0..9.0f64],
        angles in angles_3d(),
        rotate in any::<bool>(),
    ) {
        let (lattice, rho) = lattice_3d(kind, d);
        let sides = if ball { [0.5 * sides[0] + 1.0; 3] } else { sides };
        let shape = shape_3d(ball, d, corner, sides);
        let r = if rotate { D3::rotation_from_degrees(&angles).unwrap() } else { D3::rotation_identity() };
        let p = SpecimenBuilder::new(lattice.as_ref(), shape.clone()).orientation(r).build().unwrap();
        prop_assert_eq!(p.lattice.as_str(), lattice.name());
        check_packing(lattice.as_ref(), rho, &shape, &p)?;
    }

    #[test]
    fn lattice_2d_interior_and_volume(
        kind in 0usize..2,
        d in 1e-4..1e-2f64,
        h in 1e-4..1e-2f64,
        ball in any::<bool>(),
        corner in [-5.0..5.0f64, -5.0..5.0f64],
        sides in [4.0..15.0f64, 4.0..15.0f64],
        angle in -180.0..180.0f64,
        rotate in any::<bool>(),
    ) {
        let (lattice, rho) = lattice_2d(kind, d, h);
        let sides = if ball { [0.5 * sides[0] + 1.0; 2] } else { sides };
        let shape = shape_2d(ball, d, corner, sides);
        let r = if rotate { D2::rotation_from_degrees(&[angle]).unwrap() } else { D2::rotation_identity() };
        let p = SpecimenBuilder::new(lattice.as_ref(), shape.clone()).orientation(r).build().unwrap();
        prop_assert!((p.thickness - h).abs() <= 1e-14 * h);
        check_packing(lattice.as_ref(), rho, &shape, &p)?;
    }

    #[test]
    fn lattice_3d_rigid_motion(
        kind in 0usize..3,
        d in 1e-4..1e-2f64,
        ball in any::<bool>(),
        sides in [3.0..7.0f64, 3.0..7.0f64, 3.0..7.0f64],
        lattice_angles in angles_3d(),
        motion_angles in angles_3d(),
        shift in [-20.0..20.0f64, -20.0..20.0f64, -20.0..20.0f64],
    ) {
        let (lattice, _) = lattice_3d(kind, d);
        let shape = shape_3d(ball, d, [0.0; 3], sides);
        let region = Shape::ball(Vector3::from(sides) * (0.5 * d), 1.5 * d);
        let r = D3::rotation_from_degrees(&lattice_angles).unwrap();
        let q = D3::rotation_from_degrees(&motion_angles).unwrap();
        let t = Vector3::from(shift) * d;
        let origin = shape.bounds().unwrap().0 + Vector3::repeat(0.5 * d);
        let base = SpecimenBuilder::new(lattice.as_ref(), shape.clone())
            .orientation(r)
            .origin(origin)
            .region(region.clone(), 3)
            .build()
            .unwrap();
        // pure translation of the shape itself, default origin
        let translated = match &shape {
            Shape::Box { lo, hi } => Shape::cuboid(lo + t, hi + t),
            Shape::Ball { centre, radius } => Shape::ball(centre + t, *radius),
            _ => unreachable!(),
        };
        let moved = SpecimenBuilder::new(lattice.as_ref(), translated)
            .orientation(r)
            .region(region.clone().transformed(D3::rotation_identity(), t), 3)
            .build()
            .unwrap();
        check_rigid_motion(&base, &moved, &D3::rotation_identity(), &t)?;
        // rotation and translation: shape, region, origin and lattice move together
        let moved = SpecimenBuilder::new(lattice.as_ref(), shape.transformed(q, t))
            .orientation(q * r)
            .origin(q * origin + t)
            .region(region.transformed(q, t), 3)
            .build()
            .unwrap();
        check_rigid_motion(&base, &moved, &q, &t)?;
    }

    #[test]
    fn lattice_2d_rigid_motion(
        kind in 0usize..2,
        d in 1e-4..1e-2f64,
        ball in any::<bool>(),
        sides in [3.0..12.0f64, 3.0..12.0f64],
        lattice_angle in -180.0..180.0f64,
        motion_angle in -180.0..180.0f64,
        shift in [-20.0..20.0f64, -20.0..20.0f64],
    ) {
        let (lattice, _) = lattice_2d(kind, d, 1e-3);
        let shape = shape_2d(ball, d, [0.0; 2], sides);
        let region = Shape::ball(Vector2::from(sides) * (0.5 * d), 1.5 * d);
        let r = D2::rotation_from_degrees(&[lattice_angle]).unwrap();
        let q = D2::rotation_from_degrees(&[motion_angle]).unwrap();
        let t = Vector2::from(shift) * d;
        let origin = shape.bounds().unwrap().0 + Vector2::repeat(0.5 * d);
        let base = SpecimenBuilder::new(lattice.as_ref(), shape.clone())
            .orientation(r)
            .origin(origin)
            .region(region.clone(), 3)
            .build()
            .unwrap();
        let moved = SpecimenBuilder::new(lattice.as_ref(), shape.transformed(q, t))
            .orientation(q * r)
            .origin(q * origin + t)
            .region(region.transformed(q, t), 3)
            .build()
            .unwrap();
        check_rigid_motion(&base, &moved, &q, &t)?;
    }
}

#[test]
fn unrotated_sc_and_square_boxes_are_exact() {
    let d = 2.5e-4;
    let sc = Sc::new(d).unwrap();
    let lo = Vector3::new(-1e-3, 2e-3, 0.0);
    let shape = Shape::cuboid(lo, lo + Vector3::new(8.0, 5.0, 3.0) * d);
    let p = SpecimenBuilder::new(&sc, shape).build().unwrap();
    assert_eq!(p.len(), 120);
    let total: Real = p.volumes.iter().sum();
    assert!((total - 120.0 * d.powi(3)).abs() < 1e-12 * total);
    let sq = Square::new(d, 1e-3).unwrap();
    let shape = Shape::cuboid(Vector2::zeros(), Vector2::new(7.0, 4.0) * d);
    let p = SpecimenBuilder::new(&sq, shape).build().unwrap();
    assert_eq!(p.len(), 28);
    assert_eq!(p.pairs.len(), 6 * 4 + 7 * 3);
}
