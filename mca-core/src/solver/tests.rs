//! Solver unit tests on hand-built square and simple-cubic packings (the lattice crate's
//! generators are tested on their own; these keep the core self-contained).
// Tensor components are compared by (row, column) index.
#![allow(clippy::needless_range_loop)]

use super::*;
use crate::material::IsotropicElastic;
use crate::math::{SymTensor, D3};
use crate::test_packings::{cubic, square};

/// Elastic response for one material, local to these tests.
struct Elastic(IsotropicElastic);
impl<D: Dim> ResponseFunction<D> for Elastic {
    type State = ();
    fn materials(&self) -> usize {
        1
    }
    fn elastic(&self, _id: u16) -> &IsotropicElastic {
        &self.0
    }
}

fn al() -> IsotropicElastic {
    IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap()
}

/// Drives one step of the affine velocity field `v = L x` (spins = skew L) and returns
/// the solver.
fn affine_step<D: Dim>(
    packing: &Packing<D>,
    mode: StressMode,
    l: &[[Real; 3]; 3],
    dt: Real,
    scheme: MeanStressScheme,
) -> Solver<D, Elastic> {
    let mut cfg = SolverConfig::new(mode, dt);
    cfg.mean_stress = scheme;
    let mut s: Solver<D, Elastic> = Solver::new(packing, Elastic(al()), Never, cfg).unwrap();
    for a in 0..s.automata.len() {
        let x = s.automata.pos[a];
        let mut v = D::Vector::zero();
        for r in 0..D::N {
            let mut c = 0.0;
            for q in 0..D::N {
                c += l[r][q] * x.get(q);
            }
            v.set(r, c);
        }
        s.automata.vel[a] = v;
        let w = if D::N == 2 {
            0.5 * (l[1][0] - l[0][1])
        } else {
            0.0
        };
        let mut wv = D::AngVector::zero();
        if D::N == 2 {
            wv.set(0, w);
        } else {
            wv.set(0, 0.5 * (l[2][1] - l[1][2]));
            wv.set(1, 0.5 * (l[0][2] - l[2][0]));
            wv.set(2, 0.5 * (l[1][0] - l[0][1]));
        }
        s.automata.angvel[a] = wv;
    }
    s.advance().unwrap();
    s
}

fn continuum(e: &[[Real; 3]; 3], mode: StressMode) -> Sym3Expect {
    let m = al();
    let g = m.shear();
    let lam = m.lambda();
    let lam_d = if mode == StressMode::PlaneStress {
        2.0 * g * lam / (lam + 2.0 * g)
    } else {
        lam
    };
    let nd = if mode == StressMode::ThreeD { 3 } else { 2 };
    let tr: Real = (0..nd).map(|k| e[k][k]).sum();
    let mut s = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            s[a][b] = 2.0 * g * e[a][b] + if a == b { lam_d * tr } else { 0.0 };
        }
    }
    if mode == StressMode::PlaneStrain {
        s[2][2] = lam * tr;
    }
    if mode == StressMode::PlaneStress {
        s[2][2] = 0.0;
    }
    s
}
type Sym3Expect = [[Real; 3]; 3];

fn check_interior<D: Dim>(s: &Solver<D, Elastic>, expect: &Sym3Expect, full: usize) -> Real {
    let mut worst: Real = 0.0;
    let scale = expect
        .iter()
        .flatten()
        .fold(0.0 as Real, |m, v| m.max(v.abs()));
    let complete = |a: usize| s.incidence.of(a).len() == full;
    for a in 0..s.automata.len() {
        let deep = complete(a)
            && s.incidence.of(a).iter().all(|&e| {
                let [i, j] = s.pairs.ij[(e >> 1) as usize];
                complete(i as usize) && complete(j as usize)
            });
        if !deep {
            continue;
        }
        let t = s.stress_of(a).to_sym3();
        for r in 0..3 {
            for c in 0..3 {
                worst = worst.max((t.get(r, c) - expect[r][c]).abs() / scale);
            }
        }
        let f = s.automata.force[a].norm() / (scale * s.pairs.constants(0).area);
        worst = worst.max(f);
    }
    worst
}

/// The explicit pivot is exact for automata with complete neighbourhoods, so automata
/// whose neighbours are all complete must carry the continuum stress and no force (up
/// to the geometric term of order |eps| of a finite increment).
#[test]
fn patch_test_square_explicit_pivot() {
    let p = square(7, 7, 1e-3, 0.5);
    let l = [[2e-6, 0.7e-6, 0.0], [0.7e-6, -1e-6, 0.0], [0.0; 3]];
    for mode in [StressMode::PlaneStrain, StressMode::PlaneStress] {
        let s = affine_step(&p, mode, &l, 1.0, MeanStressScheme::Explicit);
        let mut e = [[0.0; 3]; 3];
        for a in 0..2 {
            for b in 0..2 {
                e[a][b] = 0.5 * (l[a][b] + l[b][a]);
            }
        }
        let err = check_interior(&s, &continuum(&e, mode), 4);
        // Exact to first order: what is left is the geometric term of order |eps|.
        assert!(err < 1e-6, "{mode:?}: {err}");
    }
}

fn general_l() -> [[Real; 3]; 3] {
    let mut l = [[0.0; 3]; 3];
    l[0][0] = 1e-6;
    l[1][1] = -0.4e-6;
    l[2][2] = 0.3e-6;
    l[0][1] = 0.7e-6;
    l[1][0] = 0.2e-6;
    l[1][2] = 0.5e-6;
    l
}

fn sym_part(l: &[[Real; 3]; 3]) -> [[Real; 3]; 3] {
    let mut e = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            e[a][b] = 0.5 * (l[a][b] + l[b][a]);
        }
    }
    e
}

#[test]
fn patch_test_cubic_explicit_pivot() {
    let p = cubic(5, 1e-3, || 0.0);
    // Symmetric: with a spin the stress rotates with the material by ~|W| dt, which is
    // not a constitutive error (objectivity is tested on its own).
    let l = sym_part(&general_l());
    let s = affine_step(&p, StressMode::ThreeD, &l, 1.0, MeanStressScheme::Explicit);
    let err = check_interior(&s, &continuum(&sym_part(&l), StressMode::ThreeD), 6);
    assert!(err < 1e-6, "{err}");
    // The residual is the geometric second-order term: a ten times smaller increment
    // leaves a ten times smaller relative error.
    let l10: Vec<[Real; 3]> = l
        .iter()
        .map(|r| [r[0] * 0.1, r[1] * 0.1, r[2] * 0.1])
        .collect();
    let l10 = [l10[0], l10[1], l10[2]];
    let s10 = affine_step(
        &p,
        StressMode::ThreeD,
        &l10,
        1.0,
        MeanStressScheme::Explicit,
    );
    let err10 = check_interior(&s10, &continuum(&sym_part(&l10), StressMode::ThreeD), 6);
    assert!(err10 < 0.2 * err, "{err} -> {err10}");
}

/// With the converged pivot the free surfaces perturb the pivot of the first layers;
/// the perturbation decays geometrically inwards (contraction about 0.5 per layer), so
/// the centre of a 9^3 block is within 1e-3 of the continuum, and of an 11^3 block
/// closer still.
#[test]
fn converged_pivot_approaches_continuum_inside() {
    let l = general_l();
    let expect = continuum(&sym_part(&l), StressMode::ThreeD);
    let scheme = MeanStressScheme::Converged {
        tol: 1e-12,
        max_sweeps: 500,
    };
    let mut errs = Vec::new();
    for n in [7, 9, 11] {
        let s = affine_step(&cubic(n, 1e-3, || 0.0), StressMode::ThreeD, &l, 1.0, scheme);
        let c = n / 2;
        let centre = (c * n + c) * n + c;
        let t = s.stress_of(centre).to_sym3();
        let scale = expect
            .iter()
            .flatten()
            .fold(0.0 as Real, |m, v| m.max(v.abs()));
        let mut e: Real = 0.0;
        for r in 0..3 {
            for q in 0..3 {
                e = e.max((t.get(r, q) - expect[r][q]).abs() / scale);
            }
        }
        errs.push(e);
    }
    assert!(errs[1] < 1e-3, "{errs:?}");
    assert!(errs[2] < errs[1] && errs[1] < errs[0], "{errs:?}");
}

/// Offsets of 5 % of the spacing at most, from a linear congruential generator seeded
/// with `seed`.
fn jitter(mut seed: u64) -> impl FnMut() -> Real {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as Real / (1u64 << 53) as Real - 0.5) * 0.05
    }
}

/// Chebyshev-accelerated sweeps reach the fixed point of the plain sweeps, in fewer
/// sweeps; with a bound of the spectral radius far too small or too large they still do
/// (the semi-iteration converges for any bound in (0, 1) on a real spectrum).
#[test]
fn chebyshev_sweeps_reach_the_plain_fixed_point_in_fewer_sweeps() {
    let l = general_l();
    let p = cubic(9, 1e-3, jitter(7));
    let (tol, max_sweeps) = (1e-13, 500);
    let plain = affine_step(
        &p,
        StressMode::ThreeD,
        &l,
        1.0,
        MeanStressScheme::Converged { tol, max_sweeps },
    );
    let mut fast = affine_step(
        &p,
        StressMode::ThreeD,
        &l,
        1.0,
        MeanStressScheme::Chebyshev { tol, max_sweeps },
    );
    let want = plain.automata.dpivot.clone();
    let scale = want.iter().fold(0.0 as Real, |m, v| m.max(v.abs()));
    let off = |got: &[Real]| {
        got.iter()
            .zip(&want)
            .fold(0.0 as Real, |m, (a, b)| m.max((a - b).abs()))
            / scale
    };
    assert!(scale > 0.0);
    assert!(
        off(&fast.automata.dpivot) < 1e-11,
        "{}",
        off(&fast.automata.dpivot)
    );
    let (slow, quick) = (plain.last_sweeps, fast.last_sweeps);
    assert!(
        quick * 10 <= slow * 8,
        "{slow} plain sweeps, {quick} accelerated"
    );
    for rho in [0.05, 0.999] {
        fast.automata.dpivot.iter_mut().for_each(|x| *x = 0.0);
        let sweeps = fast.converge(tol, max_sweeps, rho);
        assert!(sweeps < max_sweeps, "rho {rho}: {sweeps} sweeps");
        let e = off(&fast.automata.dpivot);
        assert!(e < 1e-11, "rho {rho}: off by {e}");
    }
}

/// The gather of a block whose pairs all transmit force and share one class reads
/// neither flags nor classes, and gives the same bits as the one that does; a pair that
/// stops transmitting force turns that off.
#[test]
fn uniform_pairs_gather_the_same_bits() {
    let l = general_l();
    let mut s = affine_step(
        &cubic(5, 1e-3, || 0.0),
        StressMode::ThreeD,
        &l,
        1.0,
        MeanStressScheme::default(),
    );
    let uniform = s.pairs.uniform().copied();
    assert!(uniform.is_some());
    let (p, inc, mode) = (&s.pairs, &s.incidence, s.config.mode);
    for a in 0..s.automata.len() {
        let (v, zz) = (s.automata.volume[a], s.automata.sigma_zz_of(a));
        let with = gather::gather_one::<crate::math::D3, true, true, true>(
            a,
            v,
            zz,
            mode,
            p,
            inc,
            uniform.as_ref(),
        );
        let without =
            gather::gather_one::<crate::math::D3, true, true, true>(a, v, zz, mode, p, inc, None);
        assert_eq!(with.force, without.force);
        assert_eq!(with.torque, without.torque);
        assert_eq!(with.stress, without.stress);
        assert_eq!(with.skew, without.skew);
        assert_eq!(with.frame, without.frame);
    }
    assert!(s.automata.force.iter().any(|f| f.norm() > 0.0));
    s.pairs.active[3] = false;
    assert!(s.pairs.uniform().is_none());
}

/// An elastic scene without switching stores no stresses and leaves them ungathered in
/// its step; the on-demand ones are bit for bit what the stress gather stores, and a
/// non-finite force is still caught by the finite check.
#[test]
fn stresses_on_demand_equal_the_gathered_ones() {
    let l = general_l();
    let mut s = affine_step(
        &cubic(7, 1e-3, || 0.0),
        StressMode::ThreeD,
        &l,
        1.0,
        MeanStressScheme::default(),
    );
    assert!(!s.stress_current);
    let (stress, skew, pivot) = (
        s.stresses().into_owned(),
        s.skews().into_owned(),
        s.pivots().into_owned(),
    );
    let single: Vec<_> = (0..s.automata.len()).map(|a| s.stress_of(a)).collect();
    let single_skew: Vec<_> = (0..s.automata.len()).map(|a| s.gather_at(a).skew).collect();
    // Such a solver stores no stresses: gather them into arrays as a stepping one does.
    let n = s.automata.len();
    assert!(s.automata.stress.is_empty());
    s.automata.stress = vec![Default::default(); n];
    s.automata.pivot = vec![0.0; n];
    s.gather_stress();
    let a = &s.automata;
    assert!(
        a.stress.iter().any(|t| t.norm() > 1e4),
        "the step strains the block"
    );
    assert_eq!(stress, a.stress);
    assert_eq!(single, a.stress);
    assert_eq!(skew, single_skew);
    assert!(a.skew.is_empty(), "a step stores no skews");
    assert_eq!(pivot, a.pivot);
    s.automata.force[3].x = Real::NAN;
    match s.check_finite() {
        Err(Error::NonFinite {
            automaton: 3,
            quantity: "force",
            ..
        }) => {}
        other => panic!("expected a non-finite force at automaton 3, got {other:?}"),
    }
}

/// Without switching the reference distances are not stored: they are those of the
/// reference positions, the same bits as the distances the pairs start from, also after
/// the automata moved.
#[test]
fn reference_distances_follow_from_reference_positions() {
    let mut seed = 7u64;
    let packing = cubic(5, 1e-3, move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
        0.02 * ((seed >> 11) as Real / (1u64 << 53) as Real - 0.5)
    });
    let cfg = SolverConfig::new(StressMode::ThreeD, 1e-8);
    let mut s: Solver<D3, Elastic> = Solver::new(&packing, Elastic(al()), Never, cfg).unwrap();
    assert!(s.pairs.dist0.is_empty());
    let start = s.pairs.dist.clone();
    for a in 0..s.automata.len() {
        s.automata.vel[a] = D3::vector(&[a as Real, 0.5, -(a as Real)]) * 1e-3;
    }
    s.run(5).unwrap();
    assert_ne!(s.pairs.dist, start, "nothing moved");
    for (k, r) in start.iter().enumerate() {
        let r0 = s.pairs.reference_distance(k, &s.automata.ref_pos);
        assert_eq!(r0.to_bits(), r.to_bits(), "pair {k}");
    }
}

/// The sweeps started from the extrapolated corrections of the last steps reach the
/// state of the sweeps started from the local predictor, in fewer sweeps: a jittered
/// block set moving with an affine velocity field, so that waves run through it, for
/// 120 steps at a tight tolerance.
#[test]
fn extrapolated_pivot_start_keeps_the_state_and_saves_sweeps() {
    let p = cubic(9, 1e-3, jitter(11));
    let l = general_l();
    let run = |start: PivotStart| {
        let mut cfg = SolverConfig::new(StressMode::ThreeD, 5e-8);
        cfg.mean_stress = MeanStressScheme::Chebyshev {
            tol: 1e-12,
            max_sweeps: 500,
        };
        cfg.pivot_start = start;
        let mut s: Solver<D3, Elastic> = Solver::new(&p, Elastic(al()), Never, cfg).unwrap();
        for a in 0..s.automata.len() {
            let x = s.automata.pos[a];
            // A strain rate of about 100 / s.
            let v: [Real; 3] =
                std::array::from_fn(|r| 1e8 * (0..3).map(|q| l[r][q] * x[q]).sum::<Real>());
            s.automata.vel[a] = D3::vector(&v);
        }
        s.run(120).unwrap();
        s
    };
    let local = run(PivotStart::Local);
    let warm = run(PivotStart::Extrapolated);
    let (want, got) = (local.pivots(), warm.pivots());
    let scale = want.iter().fold(0.0 as Real, |m, v| m.max(v.abs()));
    assert!(scale > 0.0);
    let pivot_off = want
        .iter()
        .zip(got.iter())
        .fold(0.0 as Real, |m, (a, b)| m.max((a - b).abs()))
        / scale;
    let moved = local
        .automata
        .pos
        .iter()
        .zip(&local.automata.ref_pos)
        .fold(0.0 as Real, |m, (a, b)| m.max((a - b).norm()));
    let pos_off = local
        .automata
        .pos
        .iter()
        .zip(&warm.automata.pos)
        .fold(0.0 as Real, |m, (a, b)| m.max((a - b).norm()))
        / moved;
    assert!(
        pivot_off < 1e-9,
        "pivots differ by {pivot_off:.2e} of the largest"
    );
    assert!(
        pos_off < 1e-9,
        "displacements differ by {pos_off:.2e} of the largest"
    );
    // At this tolerance a step takes about 21 sweeps; a better start saves a number
    // of them, at least one a step.
    let (slow, quick) = (local.timers.sweeps, warm.timers.sweeps);
    assert!(
        quick + 120 <= slow,
        "{slow} sweeps from the local predictor, {quick} extrapolated"
    );
    eprintln!(
        "sweeps {slow} -> {quick}; pivots within {pivot_off:.1e}, displacements within {pos_off:.1e}"
    );
}
