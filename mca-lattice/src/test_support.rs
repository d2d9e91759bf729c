//! Test helpers: neighbour shells and an independent Voronoi-cell construction.

use crate::geom::splat;
use mca_core::lattice::Lattice;
use mca_core::math::{Dim, Real};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

fn sites_near_origin<D: Dim>(l: &dyn Lattice<D>, reach: Real) -> Vec<[Real; 3]> {
    let mut out = Vec::new();
    l.for_each_site(&splat::<D>(-reach), &splat::<D>(reach), &mut |p| {
        let mut c = [0.0; 3];
        for (k, ck) in c.iter_mut().enumerate().take(D::N) {
            *ck = D::component(&p, k);
        }
        out.push(c);
    });
    out
}

fn norm(c: &[Real; 3]) -> Real {
    (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
}

/// Number of sites at distance `d` from the origin site and the second-shell distance.
pub(crate) fn neighbour_shells<D: Dim>(l: &dyn Lattice<D>) -> (usize, Real) {
    let d = l.spacing();
    let sites = sites_near_origin(l, 3.0 * d);
    assert!(
        sites.iter().any(|s| norm(s) == 0.0),
        "the origin must be a site"
    );
    let first = sites
        .iter()
        .filter(|s| (norm(s) - d).abs() <= 1e-9 * d)
        .count();
    let second = sites
        .iter()
        .map(norm)
        .filter(|&r| r > d * (1.0 + 1e-6))
        .fold(Real::INFINITY, Real::min);
    assert!(
        sites
            .iter()
            .map(norm)
            .all(|r| r == 0.0 || r > d * (1.0 - 1e-9)),
        "no site closer than d"
    );
    (first, second)
}

/// Number of sites in the cube `[lo, hi]^N`.
pub(crate) fn count_in_box<D: Dim>(l: &dyn Lattice<D>, lo: Real, hi: Real) -> usize {
    let mut n = 0;
    l.for_each_site(&splat::<D>(lo), &splat::<D>(hi), &mut |_| n += 1);
    n
}

/// Builds the Voronoi cell of the origin site from its nearest-neighbour bisector
/// planes and checks the numbers the lattice reports: face count, face areas, face
/// cell volume, circumradius, consistency (C), `sum S n = 0` and the divergence identity
/// `sum S n (x) c_f = Omega I`. Returns the largest distance of a face centroid `c_f`
/// from its bond, relative to `d`.
pub(crate) fn check_cell<D: Dim>(l: &dyn Lattice<D>, circumradius: Real) -> Real {
    let d = l.spacing();
    let h = crate::generate::thickness_of(l);
    let normals: Vec<[Real; 3]> = sites_near_origin(l, 1.5 * d)
        .into_iter()
        .filter(|s| (norm(s) - d).abs() <= 1e-9 * d)
        .map(|s| [s[0] / d, s[1] / d, s[2] / d])
        .collect();
    assert_eq!(normals.len(), l.coordination());
    let q = 0.5 * d;
    let tol = 1e-10 * d;
    let feasible = |x: &[Real; 3]| {
        normals
            .iter()
            .all(|n| n[0] * x[0] + n[1] * x[1] + n[2] * x[2] <= q + tol)
    };
    // Vertices: intersections of N bisector planes that satisfy all others.
    let mut vertices: Vec<[Real; 3]> = Vec::new();
    let mut add = |x: [Real; 3]| {
        if feasible(&x)
            && !vertices
                .iter()
                .any(|v| norm(&[v[0] - x[0], v[1] - x[1], v[2] - x[2]]) < tol)
        {
            vertices.push(x);
        }
    };
    let m = normals.len();
    if D::N == 3 {
        for a in 0..m {
            for b in a + 1..m {
                for c in b + 1..m {
                    let (na, nb, nc) = (normals[a], normals[b], normals[c]);
                    let mat = Matrix3::new(
                        na[0], na[1], na[2], nb[0], nb[1], nb[2], nc[0], nc[1], nc[2],
                    );
                    if mat.determinant().abs() < 1e-9 {
                        continue;
                    }
                    let x = mat.lu().solve(&Vector3::new(q, q, q)).unwrap();
                    add([x[0], x[1], x[2]]);
                }
            }
        }
    } else {
        for a in 0..m {
            for b in a + 1..m {
                let (na, nb) = (normals[a], normals[b]);
                let mat = Matrix2::new(na[0], na[1], nb[0], nb[1]);
                if mat.determinant().abs() < 1e-9 {
                    continue;
                }
                let x = mat.lu().solve(&Vector2::new(q, q)).unwrap();
                add([x[0], x[1], 0.0]);
            }
        }
    }
    let rmax = vertices.iter().map(norm).fold(0.0, Real::max);
    assert!(
        (rmax - circumradius).abs() < 1e-9 * d,
        "circumradius {rmax} vs {circumradius}"
    );
    // Faces: polygon (3D) or segment (2D) of the vertices on each plane.
    let mut volume = 0.0;
    let mut cons = [[0.0; 3]; 3];
    let mut sum_sn = [0.0; 3];
    let mut div = [[0.0; 3]; 3];
    let mut max_offset: Real = 0.0;
    for n in &normals {
        let on: Vec<[Real; 3]> = vertices
            .iter()
            .copied()
            .filter(|v| (n[0] * v[0] + n[1] * v[1] + n[2] * v[2] - q).abs() < tol)
            .collect();
        let (area, centroid) = if D::N == 3 {
            polygon_area_centroid(&on, n)
        } else {
            assert_eq!(on.len(), 2);
            let (a, b) = (on[0], on[1]);
            let len = norm(&[a[0] - b[0], a[1] - b[1], 0.0]);
            (len * h, [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.0])
        };
        assert!(
            (area - l.face_area()).abs() < 1e-9 * l.face_area(),
            "face area {area} vs {}",
            l.face_area()
        );
        let off: Real = (0..3)
            .map(|k| (centroid[k] - q * n[k]).powi(2))
            .sum::<Real>()
            .sqrt();
        max_offset = max_offset.max(off / d);
        for k in 0..3 {
            sum_sn[k] += area * n[k];
            for j in 0..3 {
                cons[k][j] += area * q * n[k] * n[j];
                div[k][j] += area * n[k] * centroid[j];
            }
        }
        volume += area * q / D::N as Real;
    }
    let omega = l.cell_volume();
    assert!(
        (volume - omega).abs() < 1e-9 * omega,
        "cell volume {volume} vs {omega}"
    );
    for k in 0..3 {
        assert!(sum_sn[k].abs() < 1e-12 * l.face_area());
        for j in 0..3 {
            let want = if j == k && k < D::N { 1.0 } else { 0.0 };
            assert!(
                (cons[k][j] / omega - want).abs() < 1e-12,
                "consistency [{k}][{j}] = {}",
                cons[k][j] / omega
            );
            // divergence theorem: validates the cell construction itself
            assert!((div[k][j] / omega - want).abs() < 1e-9);
        }
    }
    max_offset
}

/// Area and centroid of a planar convex polygon given by unordered vertices.
fn polygon_area_centroid(p: &[[Real; 3]], n: &[Real; 3]) -> (Real, [Real; 3]) {
    assert!(p.len() >= 3);
    let v = |a: &[Real; 3]| Vector3::new(a[0], a[1], a[2]);
    let nn = v(n);
    let c = p.iter().map(v).sum::<Vector3<Real>>() / p.len() as Real;
    let u = (v(&p[0]) - c).normalize();
    let w = nn.cross(&u);
    let mut pts: Vec<Vector3<Real>> = p.iter().map(|a| v(a) - c).collect();
    pts.sort_by(|a, b| {
        let ta = a.dot(&w).atan2(a.dot(&u));
        let tb = b.dot(&w).atan2(b.dot(&u));
        ta.partial_cmp(&tb).unwrap()
    });
    let mut area = 0.0;
    let mut cen = Vector3::zeros();
    for k in 0..pts.len() {
        let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
        let t = 0.5 * a.cross(&b).dot(&nn);
        area += t;
        cen += (a + b) * (t / 3.0);
    }
    let g = c + cen / area;
    (area, [g[0], g[1], g[2]])
}
