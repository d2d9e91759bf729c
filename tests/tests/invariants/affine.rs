//! Formulation 11, item 7 (patch test) on free specimens: one step of an affine velocity
//! field `v = L x` with the automata spinning at the continuum spin `skew L`.
//!
//! Formulation 3.4 shows that the pair laws give `sigma_p = n . sigma n` and
//! `tau_p = (I - n n) sigma n` on every face for an affine increment, so with the
//! consistency condition (C) the average stress is the continuum stress `sigma =
//! 2G eps + lambda_d tr(eps) I` (plane strain: `sigma_zz = lambda tr eps`; plane stress:
//! `sigma_zz = 0`) and the net force and torque on an automaton with a complete
//! neighbourhood vanish. What is left is the geometric term of a finite increment, of
//! relative order `|L| dt`.
//!
//! * Explicit pivot (4.3): exact for automata whose own and whose neighbours'
//!   neighbourhoods are complete, for any specimen.
//! * Converged pivot (4.2): the pivot of the automata at a free surface differs from the
//!   continuum one (the free direction is unstrained by no pair), and the difference
//!   decays inwards by the Jacobi contraction per layer; on these small free specimens
//!   the deep interior is therefore only close to the continuum (measured and bounded
//!   below), not exact.

use crate::support::*;
use mca_core::material::StressMode;
use mca_core::math::{Real, VectorSpace};
use mca_core::response::ResponseFunction;
use mca_core::solver::{MeanStressScheme, Solver};
use mca_core::switching::SwitchingCriterion;

/// Size of the velocity gradient times `dt`: strains of 1e-7 a step.
const STRAIN: Real = 1e-7;

/// Automata whose own neighbourhood and all of whose neighbours' neighbourhoods are
/// complete (coordination `full`, the largest in the packing).
fn deep<D: Setup>(scene: &Scene<D>) -> Vec<bool> {
    let coord = scene.packing.coordination();
    let full = *coord.iter().max().unwrap_or(&0);
    let mut ok: Vec<bool> = coord.iter().map(|&c| c == full).collect();
    for p in &scene.packing.pairs {
        let (i, j) = (p.i as usize, p.j as usize);
        if coord[j] != full {
            ok[i] = false;
        }
        if coord[i] != full {
            ok[j] = false;
        }
    }
    ok
}

/// A random velocity gradient of size `STRAIN / dt` (symmetric part and spin).
fn gradient<D: Setup>(rng: &mut Rng, dt: Real) -> [[Real; 3]; 3] {
    let e = rng.symmetric::<D>();
    let w = [rng.uniform(), rng.uniform(), rng.uniform()];
    let mut l = [[0.0; 3]; 3];
    for a in 0..D::N {
        for b in 0..D::N {
            l[a][b] = e[a][b] * STRAIN / dt;
        }
    }
    // Spin: in 2D only about z.
    let skew = [[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]];
    for a in 0..D::N {
        for b in 0..D::N {
            if D::N == 3 || (a < 2 && b < 2) {
                l[a][b] += 0.5 * skew[a][b] * STRAIN / dt;
            }
        }
    }
    l
}

fn symmetric_part(l: &[[Real; 3]; 3], dt: Real) -> [[Real; 3]; 3] {
    let mut e = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            e[a][b] = 0.5 * (l[a][b] + l[b][a]) * dt;
        }
    }
    e
}

/// Geometric term of a finite increment, relative: the normals and distances of the
/// end of the step differ from the reference ones by `|L| dt`, and the stress is built
/// from the end-of-step normals, so the deviation is a few `|L| dt` (measured below
/// `2 |L| dt`). A wrong coefficient anywhere in the pair laws (e.g. the seed's
/// `1 - 2G/K`) deviates at order 1.
const GEOMETRIC: Real = 5.0 * STRAIN;

fn check_patch_explicit<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    let mut case = case.clone();
    // Sides of at least 7 d in 3D, so that every lattice has a deep interior.
    for s in case.sides.iter_mut() {
        *s = s.max(if D::N == 3 { 7.0 } else { 9.0 });
    }
    let scene = Scene::<D>::new(&case, mode);
    let flag = deep(&scene);
    let count = flag.iter().filter(|&&f| f).count();
    prop_assert!(count > 0, "no deep-interior automaton");
    let mut cfg = scene.config();
    cfg.mean_stress = MeanStressScheme::Explicit;
    let mut s = scene.elastic(cfg);
    make_kinematic(&mut s);
    let l = gradient::<D>(&mut Rng::new(case.seed), scene.dt);
    affine_step(&mut s, &l)?;
    let expect = continuum(&scene, &symmetric_part(&l, scene.dt));
    let (es, ef) = deviation(&s, &expect, &flag);
    report("patch (explicit pivot): stress deviation", es);
    report("patch (explicit pivot): force / (|sigma| S)", ef);
    let (sb, fb) = bounds(&s, &l, scene.dt);
    prop_assert!(
        es <= sb && ef <= fb,
        "{count} deep automata: stress deviation {es:e} (bound {sb:e}), \
         force {ef:e} (bound {fb:e})"
    );
    Ok(())
}

/// Bounds on the stress deviation and on the net force of a deep automaton, both
/// relative (to the largest stress component, and to it times the face area), for the
/// sampled gradient `l` rather than its nominal size (a gradient with little strain and
/// much spin exceeds the nominal one):
/// * geometric term: each face's normal turns by at most `|L dt|` during the step, so
///   the stress (weights `S q / Omega` summing to `d`) deviates by `GEOMETRIC / STRAIN`
///   times `|L dt|_F`, and the uncancelled force of the `z` faces is at most
///   `z sqrt(d) |L dt|_F` (`sqrt(d)` turns the largest component into `|sigma n|`);
/// * round-off: a distance increment `|L dt| r0` taken as a difference of positions of
///   size `|x|` carries a few `eps |x|`, relative `eps |x| / (r0 |L dt|)` per face, which
///   specimens placed away from the origin with small sampled gradients make visible.
fn bounds<D: Setup, R: ResponseFunction<D>, Sw: SwitchingCriterion<D>>(
    s: &Solver<D, R, Sw>,
    l: &[[Real; 3]; 3],
    dt: Real,
) -> (Real, Real) {
    let z = (0..s.automata.owned)
        .map(|i| s.incidence.of(i).len())
        .max()
        .unwrap_or(0) as Real;
    let frob = l
        .iter()
        .flatten()
        .map(|v| (v * dt).powi(2))
        .sum::<Real>()
        .sqrt();
    let x_max = s.automata.pos.iter().map(|x| x.norm()).fold(0.0, Real::max);
    let r0 = (0..s.pairs.len())
        .map(|k| s.pairs.reference_distance(k, &s.automata.ref_pos))
        .fold(Real::INFINITY, Real::min);
    let roundoff = 8.0 * EPS * x_max / (r0 * frob);
    let d = D::N as Real;
    (
        GEOMETRIC / STRAIN * frob + d * roundoff,
        z * (d.sqrt() * frob + roundoff),
    )
}

invariant!(patch_explicit, check_patch_explicit, 12);

/// Converged pivot: the deviation at the deep interior is bounded by the deviation at
/// the surface times the Jacobi contraction `c / (2 - c)` per layer of depth; this
/// checks that the deviation does decay inwards (it would not if the pivot were wrong
/// in the interior) and reports its size. Measured on these specimens (2-4 layers of
/// depth): 6e-5 to 0.16 relative in the deep interior, against 0.46-0.97 at the
/// surface.
fn check_patch_converged<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    let mut case = case.clone();
    for s in case.sides.iter_mut() {
        *s = s.max(if D::N == 3 { 7.0 } else { 9.0 });
    }
    let scene = Scene::<D>::new(&case, mode);
    let flag = deep(&scene);
    let mut cfg = scene.config();
    cfg.mean_stress = MeanStressScheme::Converged {
        tol: 1e-12,
        max_sweeps: 2000,
    };
    let mut s = scene.elastic(cfg);
    make_kinematic(&mut s);
    let l = gradient::<D>(&mut Rng::new(case.seed), scene.dt);
    affine_step(&mut s, &l)?;
    let expect = continuum(&scene, &symmetric_part(&l, scene.dt));
    let (deep_dev, _) = deviation(&s, &expect, &flag);
    let surface: Vec<bool> = flag.iter().map(|f| !f).collect();
    let (surf_dev, _) = deviation(&s, &expect, &surface);
    report("patch (converged pivot): deep deviation", deep_dev);
    report("patch (converged pivot): surface deviation", surf_dev);
    prop_assert!(
        deep_dev < surf_dev,
        "deep interior deviation {deep_dev:e} not below the surface's {surf_dev:e}"
    );
    Ok(())
}

invariant!(patch_converged, check_patch_converged, 8);
