//! The iterative solver against the direct one: same solution to 1e-8 on lattice
//! blocks (multigrid with several levels) and on random packings; clear errors for
//! mixed-sign pivot blocks and for a convergence failure.

use super::tests::{materials, random_packing};
use super::*;
use crate::material::{IsotropicElastic, StressMode};
use crate::math::{Dim, Real, VectorSpace, D2, D3};
use crate::packing::Packing;
use crate::test_packings::{cubic, square};
use proptest::prelude::*;

/// Tension along y: the lowest layer held in y, the highest moved by `1e-7` m in y,
/// the free rigid modes held by the automatic supports.
fn tension<D: Dim>(p: &Packing<D>) -> Vec<Constraint> {
    let y = |a: usize| p.positions[a].get(1);
    let lo = (0..p.len()).map(y).fold(Real::INFINITY, Real::min);
    let hi = (0..p.len()).map(y).fold(Real::NEG_INFINITY, Real::max);
    let tol = 0.25 * p.spacing;
    let layer = |v: Real| -> Vec<u32> {
        (0..p.len())
            .filter(|&a| (y(a) - v).abs() < tol)
            .map(|a| a as u32)
            .collect()
    };
    let comp = |v: Real| (0..D::N).map(|k| (k == 1).then_some(v)).collect();
    vec![
        Constraint::displacement("bottom", layer(lo), comp(0.0)),
        Constraint::displacement("top", layer(hi), comp(1e-7)),
    ]
}

/// Largest difference of the two solutions' displacements and rotations relative to
/// the largest displacement (rotations times the spacing).
fn difference<D: Dim>(a: &StaticSolution<D>, b: &StaticSolution<D>, d: Real) -> Real {
    let mut diff: Real = 0.0;
    let mut big: Real = 0.0;
    for i in 0..a.displacement.len() {
        big = big.max(a.displacement[i].norm());
        diff = diff.max((a.displacement[i] - b.displacement[i]).norm());
        diff = diff.max((a.rotation[i] - b.rotation[i]).norm() * d);
    }
    diff / big
}

fn iterative(pre: Preconditioner) -> LinearSolver {
    LinearSolver::Iterative(IterativeOptions {
        tolerance: 1e-12,
        max_iterations: 5000,
        preconditioner: pre,
    })
}

/// Solves `p` under tension directly and with both preconditioners; returns the
/// largest relative difference and the iterations of each.
fn compare<D: Dim>(
    p: &Packing<D>,
    mats: &[IsotropicElastic],
    mode: StressMode,
) -> (Real, [usize; 2]) {
    let model = LinearModel::new(p, mats, mode, [1.0, 1.0]).unwrap();
    let cons = tension(p);
    let direct = StaticProblem::new(&model, &cons, FactorKind::Auto, true)
        .unwrap()
        .solve(&cons, &[])
        .unwrap();
    let mut worst: Real = 0.0;
    let mut its = [0; 2];
    for (q, pre) in [Preconditioner::BlockJacobi, Preconditioner::Amg]
        .into_iter()
        .enumerate()
    {
        let problem = StaticProblem::new(&model, &cons, iterative(pre), true).unwrap();
        let sol = problem.solve(&cons, &[]).unwrap();
        assert!(sol.report.method.starts_with("PCG"));
        worst = worst.max(difference(&direct, &sol, p.spacing));
        let rel_e = (sol.energy - direct.energy).abs() / direct.energy;
        assert!(rel_e < 1e-9, "{pre:?}: energy {rel_e:.2e}");
        its[q] = sol.report.iterations;
    }
    (worst, its)
}

#[test]
fn iterative_equals_direct_3d_cubic() {
    // 10^3 automata, 6 000 motion unknowns: two multigrid levels.
    let p = cubic(10, 1e-3, || 0.0);
    let (diff, its) = compare(&p, &materials()[..1], StressMode::ThreeD);
    eprintln!("3D SC 10^3: relative difference {diff:.2e}, iterations {its:?}");
    assert!(diff < 1e-8, "{diff:.3e}");
    assert!(
        its[1] < its[0],
        "multigrid {} vs block Jacobi {}",
        its[1],
        its[0]
    );
}

#[test]
fn iterative_equals_direct_2d_square() {
    for mode in [StressMode::PlaneStress, StressMode::PlaneStrain] {
        let p = square(40, 40, 1e-3, 0.0);
        let (diff, its) = compare(&p, &materials()[..1], mode);
        eprintln!("2D square 40x40 {mode:?}: relative difference {diff:.2e}, iterations {its:?}");
        assert!(diff < 1e-8, "{diff:.3e}");
        assert!(
            its[1] < its[0],
            "multigrid {} vs block Jacobi {}",
            its[1],
            its[0]
        );
    }
}

#[test]
fn iterative_equals_direct_auxetic() {
    // nu < 0 only: the pivot block is positive definite.
    let p = cubic(6, 1e-3, || 0.0);
    let (diff, _) = compare(&p, &materials()[4..5], StressMode::ThreeD);
    assert!(diff < 1e-8, "{diff:.3e}");
}

/// The affine start of a first solve: the two outer layers of an SC block driven by a
/// uniform strain with `nu = 0` (the affine field is then the exact solution, see the
/// static patch test) are solved by the start alone, without an iteration.
#[test]
fn affine_start_solves_a_patch_test_without_iterations() {
    let (n, d) = (8, 1e-3);
    let p = cubic(n, d, || 0.0);
    let al = IsotropicElastic::new(70e9, 0.0, 2700.0).unwrap();
    let model = LinearModel::new(&p, &[al], StressMode::ThreeD, [1.0, 1.0]).unwrap();
    let e = [
        [1e-4, 3e-5, -2e-5],
        [3e-5, -4e-5, 1e-5],
        [-2e-5, 1e-5, 6e-5],
    ];
    let affine = |a: usize, r: usize| -> Real { (0..3).map(|q| e[r][q] * p.positions[a][q]).sum() };
    let layer = |a: usize| {
        let c = [a % n, (a / n) % n, a / (n * n)];
        c.iter().any(|&v| v < 2 || v + 2 >= n)
    };
    let cons: Vec<Constraint> = (0..p.len())
        .filter(|&a| layer(a))
        .map(|a| {
            let u = (0..3).map(|r| Some(affine(a, r))).collect();
            Constraint::displacement("drive", vec![a as u32], u).fix_rotation(3)
        })
        .collect();
    let problem = StaticProblem::new(&model, &cons, iterative(Preconditioner::Amg), true).unwrap();
    let sol = problem.solve(&cons, &[]).unwrap();
    assert_eq!(sol.report.iterations, 0);
    let big = 1e-4 * d * n as Real;
    for a in (0..p.len()).filter(|&a| !layer(a)) {
        for r in 0..3 {
            let err = (sol.displacement[a][r] - affine(a, r)).abs();
            assert!(err < 1e-9 * big, "automaton {a} component {r}: {err:.3e}");
        }
    }
}

/// A load step proportional to the previous one (the ramp of a linear scene) is the
/// same multiple of the previous solution, found without an iteration; a load that is
/// not proportional still iterates, and both equal the direct solution.
#[test]
fn proportional_load_step_reuses_the_previous_solution() {
    let p = cubic(8, 1e-3, || 0.0);
    let model = LinearModel::new(&p, &materials()[..1], StressMode::ThreeD, [1.0, 1.0]).unwrap();
    let scaled = |cons: &[Constraint], f: Real| -> Vec<Constraint> {
        cons.iter()
            .map(|c| {
                let mut c = c.clone();
                c.displacement.iter_mut().flatten().for_each(|v| *v *= f);
                c
            })
            .collect()
    };
    let first = tension(&p);
    let problem = StaticProblem::new(&model, &first, iterative(Preconditioner::Amg), true).unwrap();
    let direct = StaticProblem::new(&model, &first, FactorKind::Auto, true).unwrap();
    let s1 = problem.solve(&first, &[]).unwrap();
    assert!(s1.report.iterations > 0);
    let second = scaled(&first, 2.5);
    let s2 = problem.solve(&second, &[]).unwrap();
    assert_eq!(s2.report.iterations, 0);
    let d2 = direct.solve(&second, &[]).unwrap();
    let diff = difference(&d2, &s2, p.spacing);
    assert!(diff < 1e-8, "proportional step against direct: {diff:.3e}");
    // The bottom layer moved too: not a multiple of the previous load.
    let mut third = scaled(&first, 3.0);
    third[0].displacement[1] = Some(1e-7);
    let s3 = problem.solve(&third, &[]).unwrap();
    assert!(
        s3.report.iterations > 0,
        "a new load direction must iterate"
    );
    let d3 = direct.solve(&third, &[]).unwrap();
    let diff = difference(&d3, &s3, p.spacing);
    assert!(diff < 1e-8, "new load direction against direct: {diff:.3e}");
}

#[test]
fn mixed_sign_pivot_block_is_refused() {
    let mut p = cubic(4, 1e-3, || 0.0);
    for (a, m) in p.materials.iter_mut().enumerate() {
        *m = (a % 2) as u16;
    }
    let mats = [materials()[0], materials()[4]];
    let model = LinearModel::new(&p, &mats, StressMode::ThreeD, [1.0, 1.0]).unwrap();
    let cons = tension(&p);
    let err = StaticProblem::new(&model, &cons, iterative(Preconditioner::Amg), true)
        .err()
        .expect("mixed nu signs must be refused")
        .to_string();
    assert!(err.contains("nu > 0 and nu < 0"), "{err}");
}

#[test]
fn convergence_failure_names_iterations_and_residual() {
    let p = cubic(6, 1e-3, || 0.0);
    let model = LinearModel::new(&p, &materials()[..1], StressMode::ThreeD, [1.0, 1.0]).unwrap();
    let cons = tension(&p);
    let opts = IterativeOptions {
        tolerance: 1e-12,
        max_iterations: 3,
        preconditioner: Preconditioner::BlockJacobi,
    };
    let problem = StaticProblem::new(&model, &cons, LinearSolver::Iterative(opts), true).unwrap();
    let err = problem.solve(&cons, &[]).unwrap_err().to_string();
    assert!(err.contains("did not converge: 3 iterations"), "{err}");
    assert!(err.contains("relative residual"), "{err}");
}

#[test]
fn auto_picks_by_size_and_dimension() {
    let o = IterativeOptions::default();
    let auto = LinearSolver::Auto(o);
    assert_eq!(
        auto.resolve(AUTO_ITERATIVE_3D + 1, 3),
        LinearSolver::Iterative(o)
    );
    assert_eq!(
        auto.resolve(AUTO_ITERATIVE_3D, 3),
        LinearSolver::Direct(FactorKind::Auto)
    );
    assert_eq!(
        auto.resolve(AUTO_ITERATIVE_3D + 1, 2),
        LinearSolver::Direct(FactorKind::Auto)
    );
    assert_eq!(
        auto.resolve(AUTO_ITERATIVE_2D + 1, 2),
        LinearSolver::Iterative(o)
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// Random non-lattice packings (jittered grid, random faces, lever splits and up
    /// to four materials with nu in [0, 0.45]): iterative = direct to 1e-8.
    #[test]
    fn iterative_equals_direct_random(seed in 0u64..1000, mats in 1usize..=4, three in any::<bool>()) {
        let diff = if three {
            let p = random_packing::<D3>(5, 1e-3, 0.15, seed, mats);
            compare(&p, &materials()[..mats], StressMode::ThreeD).0
        } else {
            let p = random_packing::<D2>(12, 1e-3, 0.15, seed, mats);
            compare(&p, &materials()[..mats], StressMode::PlaneStrain).0
        };
        prop_assert!(diff < 1e-8, "difference {:.3e}", diff);
    }
}
