//! The surface correction of face areas (`docs/surface-correction.md`; a modelling choice
//! beyond the formulation).
//!
//! An automaton on a free face of an FCC, HCP or hexagonal specimen misses the oblique
//! pairs of the free side, and those carried part of the stress in the face's plane.
//! Its frame `F_i = sum_j S_ij q0_ij n (x) n / Omega_i`, the identity for a complete
//! neighbourhood (formulation 1.3 (C)), falls short in the tangential directions: 3/4
//! on a (001) face of FCC, 5/6 along a close-packed row of the hexagonal lattice. The
//! surface layer then carries that share of an in-plane stress, and a specimen is
//! compliant by a term of first order in the automaton size. SC and square faces miss
//! only the pairs normal to them and keep `F = I` in the face.
//!
//! The correction scales the face area (and the face moments) of each pair whose two
//! ends both lack neighbours by a factor `lambda`, so that every surface automaton's
//! frame is the identity on its tangent space `T_i`: `P (F' - I) P = 0` with `P` the
//! projector on `T_i`. Pairs to interior automata keep their faces, so interior frames
//! stay exact. `T_i` is the complement of the span of the free normals: the
//! directions `nu` (the axes and the automaton's missing-face direction) with no pair
//! of the automaton pointing to their side (`n . nu <= 0` for every pair). A face has
//! one free normal, an edge two (its tangent space is the edge), a corner three (no
//! condition). An automaton without a free normal (a lone vacancy, a rough spot)
//! gets no condition either.
//!
//! The factors solve the least-squares problem
//! `min sum_i |P_i (F'_i - I) P_i|^2 + mu sum_k (lambda_k - 1)^2` (the small `mu` only
//! fixes the factors no condition sees at 1) by conjugate gradients on its normal
//! equations. On flat faces the conditions are met exactly: `lambda = 3/2` for the
//! in-plane pairs of a (001) FCC face, `5/4` along a close-packed hexagonal row, 1 on
//! SC and square faces.

use mca_core::math::{Dim, Real, VectorSpace};
use mca_core::packing::Packing;

/// Automata whose frame differs from the identity by more than this count as surface.
const FRAME_TOLERANCE: Real = 1e-9;
/// A pair points to a free normal's side when `n . nu` exceeds this.
const SIDE_TOLERANCE: Real = 1e-6;
/// Weight of `(lambda - 1)^2` against the frame residuals.
const REGULARISATION: Real = 1e-10;
/// The largest factor.
const LAMBDA_MAX: Real = 4.0;
/// Rounds of holding the factors the solve would take below 1.
const MAX_ROUNDS: usize = 8;

/// What [`correct_surface`] did.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurfaceReport {
    /// Automata with missing neighbours.
    pub surface_automata: usize,
    /// Of those, the automata with a tangent-space condition (faces and edges).
    pub conditioned_automata: usize,
    /// Pairs between two surface automata (the ones whose faces may change).
    pub surface_pairs: usize,
    /// Smallest factor applied to a face area.
    pub lambda_min: Real,
    /// Largest factor applied to a face area.
    pub lambda_max: Real,
    /// Factors clamped to the largest, 4.
    pub clamped: usize,
    /// Largest `|P (F - I) P|` (largest entry) over the conditioned automata before the
    /// correction.
    pub residual_before: Real,
    /// The same after the correction.
    pub residual_after: Real,
}

/// The conditions of one automaton in the least-squares problem: the nine entries of
/// `(F - I) P` (its frame on the tangent space), then the three of `P v` (the tangential
/// part of `v = sum_j S_ij q0_ij n / Omega_i`, so that a homogeneous tangential stress
/// leaves the automaton in equilibrium).
type Flat = [Real; 12];

/// The conditions' part of one pair end: frame dyad `s n (x) n` and force term `s n`
/// (`n` pointing from the automaton to its neighbour), through the projector `p`.
fn conditions(p: &[[Real; 3]; 3], m: &[[Real; 3]; 3], v: &[Real; 3]) -> Flat {
    let mut out = [0.0; 12];
    for r in 0..3 {
        for c in 0..3 {
            out[3 * r + c] = (0..3).map(|t| m[r][t] * p[t][c]).sum();
        }
        out[9 + r] = (0..3).map(|t| p[r][t] * v[t]).sum();
    }
    out
}

fn dyad(u: &[Real; 3], s: Real) -> [[Real; 3]; 3] {
    let mut m = [[0.0; 3]; 3];
    for r in 0..3 {
        for c in 0..3 {
            m[r][c] = s * u[r] * u[c];
        }
    }
    m
}

fn dot12(a: &Flat, b: &Flat) -> Real {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn max_abs(a: &Flat) -> Real {
    a.iter().fold(0.0, |m, x| m.max(x.abs()))
}

fn xyz<D: Dim>(v: &D::Vector) -> [Real; 3] {
    let mut a = [0.0; 3];
    for (k, c) in a.iter_mut().enumerate().take(D::N) {
        *c = v.get(k);
    }
    a
}

/// The projector on the complement of a one-dimensional span of `normals` in the first
/// `n` dimensions; `None` when the normals span more than one direction (they differ by
/// more than 1e-3 from their mean's direction).
fn tangent_projector(normals: &[[Real; 3]], n: usize) -> Option<[[Real; 3]; 3]> {
    let mut m = [0.0; 3];
    for v in normals {
        for k in 0..3 {
            m[k] += v[k];
        }
    }
    let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
    if len < 1e-9 {
        return None;
    }
    let b = [m[0] / len, m[1] / len, m[2] / len];
    let off = |v: &[Real; 3]| {
        let d = v[0] * b[0] + v[1] * b[1] + v[2] * b[2];
        ((v[0] - d * b[0]).powi(2) + (v[1] - d * b[1]).powi(2) + (v[2] - d * b[2]).powi(2)).sqrt()
    };
    if normals.iter().any(|v| off(v) > 1e-3) {
        return None;
    }
    let mut p = [[0.0; 3]; 3];
    for (r, row) in p.iter_mut().enumerate().take(n) {
        for (c, x) in row.iter_mut().enumerate().take(n) {
            *x = if r == c { 1.0 } else { 0.0 } - b[r] * b[c];
        }
    }
    Some(p)
}

/// Scales the face areas and face moments of the pairs between surface automata so that
/// every surface automaton's frame is the identity on its tangent space (module
/// documentation); returns what it did. Packings without surface automata are left as
/// they are.
pub fn correct_surface<D: Dim>(packing: &mut Packing<D>) -> SurfaceReport {
    let n = packing.len();
    let dims = D::N;
    // Pair directions from i to j, and each automaton's frame and pair list.
    let dirs: Vec<[Real; 3]> = packing
        .pairs
        .iter()
        .map(|g| {
            let e = xyz::<D>(&(packing.positions[g.j as usize] - packing.positions[g.i as usize]));
            let r = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
            [e[0] / r, e[1] / r, e[2] / r]
        })
        .collect();
    let mut frame = vec![[[0.0; 3]; 3]; n];
    let mut inward = vec![[0.0; 3]; n];
    let mut ends: Vec<Vec<(usize, Real)>> = vec![Vec::new(); n];
    for (k, g) in packing.pairs.iter().enumerate() {
        for (side, (a, sign)) in [(g.i as usize, 1.0), (g.j as usize, -1.0)]
            .into_iter()
            .enumerate()
        {
            let s = g.area * g.q0[side] / packing.volumes[a];
            let u = dirs[k];
            for r in 0..3 {
                inward[a][r] += s * sign * u[r];
                for c in 0..3 {
                    frame[a][r][c] += s * u[r] * u[c];
                }
            }
            ends[a].push((k, sign));
        }
    }
    let surface: Vec<bool> = frame
        .iter()
        .map(|f| {
            (0..dims).any(|r| {
                (0..dims)
                    .any(|c| (f[r][c] - if r == c { 1.0 } else { 0.0 }).abs() > FRAME_TOLERANCE)
            })
        })
        .collect();
    let mut report = SurfaceReport {
        surface_automata: surface.iter().filter(|&&s| s).count(),
        lambda_min: 1.0,
        lambda_max: 1.0,
        ..SurfaceReport::default()
    };
    if report.surface_automata == 0 {
        return report;
    }

    // Tangent projectors of the conditioned automata.
    let mut projector: Vec<Option<[[Real; 3]; 3]>> = vec![None; n];
    for a in (0..n).filter(|&a| surface[a]) {
        let mut candidates: Vec<[Real; 3]> = Vec::with_capacity(7);
        for k in 0..dims {
            for s in [1.0, -1.0] {
                let mut e = [0.0; 3];
                e[k] = s;
                candidates.push(e);
            }
        }
        let m = inward[a];
        let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
        if len > 1e-9 {
            candidates.push([-m[0] / len, -m[1] / len, -m[2] / len]);
        }
        let free: Vec<[Real; 3]> = candidates
            .into_iter()
            .filter(|nu| {
                ends[a].iter().all(|&(k, sign)| {
                    let u = dirs[k];
                    sign * (u[0] * nu[0] + u[1] * nu[1] + u[2] * nu[2]) <= SIDE_TOLERANCE
                })
            })
            .collect();
        // No side is free of pairs (the inner automata of a zigzag face, a rough
        // spot): the normal is the direction of the missing faces.
        let free = if free.is_empty() && len > 1e-9 {
            vec![[-m[0] / len, -m[1] / len, -m[2] / len]]
        } else {
            free
        };
        // Faces only: at an edge the conditions of the edge and of its two faces
        // contradict each other (the edge of an FCC box asks its pairs for a factor of
        // 2, its faces for 3/2), and the faces weigh more (first order in the automaton
        // size against second).
        if let Some(p) = tangent_projector(&free, dims) {
            projector[a] = Some(p);
        }
    }

    // Residuals before, and the unknowns: pairs between two surface automata.
    let identity = |r: usize, c: usize| if r == c && r < dims { 1.0 } else { 0.0 };
    let mut r0: Vec<Flat> = vec![[0.0; 12]; n];
    for a in 0..n {
        if let Some(p) = &projector[a] {
            let mut d = frame[a];
            for (r, row) in d.iter_mut().enumerate() {
                for (c, x) in row.iter_mut().enumerate() {
                    *x -= identity(r, c);
                }
            }
            r0[a] = conditions(p, &d, &inward[a]);
            report.conditioned_automata += 1;
            report.residual_before = report.residual_before.max(max_abs(&r0[a]));
        }
    }
    let unknowns: Vec<usize> = (0..packing.pairs.len())
        .filter(|&k| {
            let g = &packing.pairs[k];
            surface[g.i as usize] && surface[g.j as usize]
        })
        .collect();
    report.surface_pairs = unknowns.len();
    // Each unknown's column: (automaton, P A P) for each end with a condition.
    let columns: Vec<Vec<(usize, Flat)>> = unknowns
        .iter()
        .map(|&k| {
            let g = &packing.pairs[k];
            [(g.i as usize, 0, 1.0), (g.j as usize, 1, -1.0)]
                .into_iter()
                .filter_map(|(a, side, sign)| {
                    projector[a].as_ref().map(|p| {
                        let s = g.area * g.q0[side] / packing.volumes[a];
                        let u = dirs[k];
                        let v = [sign * s * u[0], sign * s * u[1], sign * s * u[2]];
                        (a, conditions(p, &dyad(&u, s), &v))
                    })
                })
                .collect()
        })
        .collect();

    // The factors, none below 1: unknowns the solve would weaken are held at 1 and the
    // rest solved again (a few rounds; each only adds to the held set).
    let m = unknowns.len();
    let mut free = vec![true; m];
    let mut x = vec![0.0; m];
    for _ in 0..MAX_ROUNDS {
        x = least_squares(&columns, &r0, &free);
        let mut held = false;
        for (f, xk) in free.iter_mut().zip(&x) {
            if *f && *xk < 0.0 {
                *f = false;
                held = true;
            }
        }
        if !held {
            break;
        }
    }
    let mut lambda = vec![1.0; m];
    for (l, xk) in lambda.iter_mut().zip(&x) {
        let v = 1.0 + xk.max(0.0);
        *l = v.min(LAMBDA_MAX);
        if *l != v {
            report.clamped += 1;
        }
    }
    let mut jd = vec![[0.0; 12]; n];
    let applied: Vec<Real> = lambda.iter().map(|l| l - 1.0).collect();
    apply_j(&columns, &applied, &mut jd);
    for a in 0..n {
        if projector[a].is_some() {
            let mut after = r0[a];
            for (v, j) in after.iter_mut().zip(&jd[a]) {
                *v += j;
            }
            report.residual_after = report.residual_after.max(max_abs(&after));
        }
    }
    for (&k, &l) in unknowns.iter().zip(&lambda) {
        let g = &mut packing.pairs[k];
        g.area *= l;
        g.face_inertia *= l;
        g.face_polar *= l;
        report.lambda_min = report.lambda_min.min(l);
        report.lambda_max = report.lambda_max.max(l);
    }
    report
}

/// `out = J x`: each automaton's conditions from the unknowns `x` (`columns[k]` lists
/// the automata unknown `k` enters and its part of their conditions).
fn apply_j(columns: &[Vec<(usize, Flat)>], x: &[Real], out: &mut [Flat]) {
    out.iter_mut().for_each(|o| *o = [0.0; 12]);
    for (col, &xk) in columns.iter().zip(x) {
        for (a, g) in col {
            for (o, gv) in out[*a].iter_mut().zip(g) {
                *o += xk * gv;
            }
        }
    }
}

/// The least-squares unknowns `x` (held at 0 where `free` is false): conjugate gradients
/// on `(J^T J + mu) x = -J^T r0`, from 0.
fn least_squares(columns: &[Vec<(usize, Flat)>], r0: &[Flat], free: &[bool]) -> Vec<Real> {
    let m = columns.len();
    // `out = (J^T J + mu) x` on the free unknowns, from `jx = J x`.
    let normal = |jx: &[Flat], x: &[Real], out: &mut [Real]| {
        for (k, o) in out.iter_mut().enumerate() {
            *o = if free[k] {
                columns[k]
                    .iter()
                    .map(|(a, g)| dot12(g, &jx[*a]))
                    .sum::<Real>()
                    + REGULARISATION * x[k]
            } else {
                0.0
            };
        }
    };
    let mut x = vec![0.0; m];
    let mut r = vec![0.0; m];
    normal(r0, &x, &mut r);
    r.iter_mut().for_each(|v| *v = -*v);
    let mut d = r.clone();
    let mut jd = vec![[0.0; 12]; r0.len()];
    let mut ad = vec![0.0; m];
    let mut rr: Real = r.iter().map(|v| v * v).sum();
    let stop = rr * 1e-28;
    for _ in 0..20 * m.max(10) {
        if rr <= stop || rr == 0.0 {
            break;
        }
        apply_j(columns, &d, &mut jd);
        normal(&jd, &d, &mut ad);
        let dad: Real = d.iter().zip(&ad).map(|(p, q)| p * q).sum();
        if dad <= 0.0 {
            break;
        }
        let alpha = rr / dad;
        for k in 0..m {
            x[k] += alpha * d[k];
            r[k] -= alpha * ad[k];
        }
        let rr_new: Real = r.iter().map(|v| v * v).sum();
        let beta = rr_new / rr;
        rr = rr_new;
        for k in 0..m {
            d[k] = r[k] + beta * d[k];
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Fcc, Hexagonal, Sc, Shape, SpecimenBuilder, Square};
    use mca_core::lattice::Lattice;
    use mca_core::math::{Dim, D2, D3};

    fn block3(lattice: &dyn Lattice<D3>, cells: f64) -> Packing<D3> {
        let l = cells * lattice.spacing();
        let shape = Shape::<D3>::cuboid(D3::vector(&[0.0; 3]), D3::vector(&[l, l, l]));
        SpecimenBuilder::new(lattice, shape).build().unwrap()
    }

    fn block2(lattice: &dyn Lattice<D2>, cells: f64) -> Packing<D2> {
        let l = cells * lattice.spacing();
        let shape = Shape::<D2>::cuboid(D2::vector(&[0.0; 2]), D2::vector(&[l, l]));
        SpecimenBuilder::new(lattice, shape).build().unwrap()
    }

    /// Each pair's factor: its area over the lattice's.
    fn factors<D: Dim>(p: &Packing<D>, s0: Real) -> Vec<Real> {
        p.pairs.iter().map(|g| g.area / s0).collect()
    }

    /// The smallest and largest coordinate along `axis`.
    fn extent<D: Dim>(p: &Packing<D>, axis: usize) -> (Real, Real) {
        p.positions
            .iter()
            .fold((Real::MAX, Real::MIN), |(lo, hi), x| {
                (lo.min(x.get(axis)), hi.max(x.get(axis)))
            })
    }

    #[test]
    fn sc_and_square_faces_are_left_as_they_are() {
        let lattice = Sc::new(1e-3).unwrap();
        let mut p = block3(&lattice, 5.0);
        let r = correct_surface(&mut p);
        assert!(
            r.surface_automata > 0 && r.conditioned_automata > 0,
            "{r:?}"
        );
        assert!(r.residual_before < 1e-12, "{r:?}");
        for f in factors(&p, lattice.face_area()) {
            assert!((f - 1.0).abs() < 1e-9, "{f}");
        }
        let lattice = Square::new(1e-3, 1e-3).unwrap();
        let mut q = block2(&lattice, 6.0);
        let r = correct_surface(&mut q);
        assert!(r.residual_before < 1e-12, "{r:?}");
        for f in factors(&q, lattice.face_area()) {
            assert!((f - 1.0).abs() < 1e-9, "{f}");
        }
    }

    #[test]
    fn an_fcc_face_gets_three_halves_on_its_in_plane_pairs() {
        let lattice = Fcc::new(1e-3).unwrap();
        let mut p = block3(&lattice, 6.0);
        let c = p.coordination();
        let r = correct_surface(&mut p);
        assert!(r.residual_before > 0.2, "{r:?}");
        assert!(r.residual_after < 1e-6, "{r:?}");
        assert_eq!(r.clamped, 0);
        let (lo, hi) = extent(&p, 2);
        let mut on_faces = 0;
        for (g, f) in p.pairs.iter().zip(factors(&p, lattice.face_area())) {
            let (i, j) = (g.i as usize, g.j as usize);
            let z = |a: usize| p.positions[a][2];
            let face =
                |a: usize| c[a] == 8 && ((z(a) - hi).abs() < 1e-9 || (z(a) - lo).abs() < 1e-9);
            if c[i] == 12 || c[j] == 12 {
                assert_eq!(f, 1.0, "a pair with an interior end");
            } else if face(i) && face(j) && (z(i) - z(j)).abs() < 1e-9 {
                assert!((f - 1.5).abs() < 1e-6, "{f}");
                on_faces += 1;
            }
        }
        assert!(on_faces > 20, "{on_faces}");
    }

    #[test]
    fn hexagonal_faces_carry_their_share() {
        // Rows along x: the y faces are close-packed rows, the x faces zigzag.
        let lattice = Hexagonal::new(1e-3, 1e-3).unwrap();
        let mut p = block2(&lattice, 12.0);
        let c = p.coordination();
        let r = correct_surface(&mut p);
        assert_eq!(r.clamped, 0);
        let (ylo, yhi) = extent(&p, 1);
        let (xlo, xhi) = extent(&p, 0);
        let inner = |v: Real, lo: Real, hi: Real| v > lo + 3e-3 && v < hi - 3e-3;
        let (mut rows, mut zigzag) = (0, 0);
        for (g, f) in p.pairs.iter().zip(factors(&p, lattice.face_area())) {
            let (xi, xj) = (p.positions[g.i as usize], p.positions[g.j as usize]);
            if c[g.i as usize] == 6 || c[g.j as usize] == 6 {
                assert_eq!(f, 1.0, "a pair with an interior end");
            } else if (xi[1] - xj[1]).abs() < 1e-9 && inner(xi[0], xlo, xhi) {
                // Along a close-packed row: F_xx = 2/3 lambda + 1/6 = 1.
                assert!((f - 1.25).abs() < 1e-6, "{f}");
                rows += 1;
            } else if inner(xi[1], ylo, yhi) {
                // Across a zigzag face: the outer automaton had F_yy = 1/2 and the
                // inner one 1; the pairs between them (n_y^2 = 3/4, 1/3 of the frame)
                // bring the two to 3/4 and 5/4, 2 together.
                assert!((f - 1.5).abs() < 1e-2, "{f}");
                zigzag += 1;
            }
        }
        assert!(rows > 8 && zigzag > 8, "{rows} {zigzag}");
    }

    #[test]
    fn curved_surfaces_stay_within_the_bounds() {
        let lattice = Fcc::new(1e-3).unwrap();
        let ball = Shape::<D3>::ball(D3::vector(&[0.0; 3]), 4.2e-3);
        let mut p = SpecimenBuilder::new(&lattice, ball).build().unwrap();
        let r = correct_surface(&mut p);
        assert_eq!(r.clamped, 0, "{r:?}");
        assert!(r.lambda_min >= 1.0 && r.lambda_max < 3.0, "{r:?}");
        let lattice = Hexagonal::new(1e-3, 1e-3).unwrap();
        let plate = Shape::<D2>::cuboid(D2::vector(&[-8e-3, -8e-3]), D2::vector(&[8e-3, 8e-3]))
            .difference(Shape::<D2>::ball(D2::vector(&[0.0, 0.0]), 3.3e-3));
        let mut q = SpecimenBuilder::new(&lattice, plate).build().unwrap();
        let r = correct_surface(&mut q);
        assert_eq!(r.clamped, 0, "{r:?}");
        assert!(r.lambda_min >= 1.0 && r.lambda_max < 3.0, "{r:?}");
        assert!(r.residual_after < r.residual_before, "{r:?}");
    }
}
