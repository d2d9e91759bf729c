//! Formulation 10.2: the stable time step estimate ([`Solver::stable_time_step`])
//! against the exact critical step `2 / omega_max` of small free specimens (largest
//! eigenfrequency of the linearised explicit solver, assembled by finite differences
//! of the force routine: [`mca_core::solver::critical_time_step`]).
//!
//! Measured ratios estimate / exact (free specimens of 3.5 d in 3D, 7 d in 2D, the
//! same for every Poisson ratio from -0.49 to 0.49, the critical mode rotational in
//! every case): SC 0.734, FCC 0.667, HCP 0.665, square 0.774, hexagonal 0.790 (plane
//! strain and plane stress alike). The former `0.5 r0 / c_P` was 1.01-1.15 of the
//! exact step (unstable) for `nu <= -0.3` and 0.17-0.20 (needlessly small) at
//! `nu = 0.49`: the critical modes scale with the shear modulus, not with `c_P`.

use crate::support::*;
use mca_core::material::{IsotropicElastic, StressMode};
use mca_core::math::{Real, VectorSpace, D2, D3};
use mca_core::solver::{critical_time_step, CriticalStep, Solver, SolverConfig};
use mca_core::switching::Never;
use mca_models::LinearElastic;

/// Accepted range of estimate / exact: below 1 (stable), above 0.6 (not wasting more
/// than 40 % of the admissible step).
const RATIO: (Real, Real) = (0.6, 0.95);

fn specimen<D: Setup>(kind: usize, sides: Real, angle: Real, mode: StressMode) -> Scene<D> {
    let case = Case {
        kind,
        spacing: 1e-3,
        thickness: 1.0,
        sides: [sides; 3],
        corner: [0.0; 3],
        angles: [angle, 0.5 * angle, -angle],
        young: 70e9,
        poisson: 0.3,
        density: 2700.0,
        seed: 1,
    };
    Scene::<D>::new(&case, mode)
}

/// Estimate / exact for `materials` (automaton `a` gets material `pick(a)`).
fn ratio<D: Setup>(
    scene: &Scene<D>,
    materials: Vec<IsotropicElastic>,
    pick: impl Fn(usize) -> u16,
    couple_factors: [Real; 2],
) -> (Real, CriticalStep) {
    let mut packing = scene.packing.clone();
    for (a, m) in packing.materials.iter_mut().enumerate() {
        *m = pick(a);
    }
    let response = LinearElastic::new(materials).unwrap();
    let mut cfg = SolverConfig::new(scene.mode, 1e-9);
    cfg.couple_factors = couple_factors;
    let s = Solver::new(&packing, response.clone(), Never, cfg).unwrap();
    let exact = critical_time_step(&packing, &response, &Never, cfg).unwrap();
    (s.stable_time_step() / exact.dt_crit, exact)
}

fn check_lattice<D: Setup>(kind: usize, sides: Real, mode: StressMode, name: &str) {
    let scene = specimen::<D>(kind, sides, 17.0, mode);
    for nu in [-0.49, -0.2, 0.0, 0.3, 0.45, 0.49] {
        let m = IsotropicElastic::new(70e9, nu, 2700.0).unwrap();
        let (r, exact) = ratio(&scene, vec![m], |_| 0, [1.0, 1.0]);
        let cp = m.split(mode).p_wave;
        eprintln!(
            "{name} {mode:?} nu {nu}: estimate / exact {r:.3} (exact dt c_P / r0 = {:.3}, \
             rotational mode {}, asymmetry {:.1e})",
            exact.dt_crit * cp / 1e-3,
            exact.rotational,
            exact.asymmetry
        );
        assert!(
            r > RATIO.0 && r < RATIO.1,
            "{name} {mode:?} nu = {nu}: estimate / exact = {r}"
        );
        // The linearised elastic law is conservative: symmetric stiffness up to the
        // finite-difference error of the probe (1e-7 of r0).
        assert!(
            exact.asymmetry < 1e-5,
            "{name}: asymmetry {}",
            exact.asymmetry
        );
    }
}

#[test]
fn estimate_against_exact_sc() {
    check_lattice::<D3>(0, 3.5, StressMode::ThreeD, "SC");
}

#[test]
fn estimate_against_exact_fcc() {
    check_lattice::<D3>(1, 3.5, StressMode::ThreeD, "FCC");
}

#[test]
fn estimate_against_exact_hcp() {
    check_lattice::<D3>(2, 3.5, StressMode::ThreeD, "HCP");
}

#[test]
fn estimate_against_exact_square() {
    check_lattice::<D2>(0, 7.0, StressMode::PlaneStrain, "square");
    check_lattice::<D2>(0, 7.0, StressMode::PlaneStress, "square");
}

#[test]
fn estimate_against_exact_hexagonal() {
    check_lattice::<D2>(1, 7.0, StressMode::PlaneStrain, "hexagonal");
    check_lattice::<D2>(1, 7.0, StressMode::PlaneStress, "hexagonal");
}

/// Heterogeneous specimens: a bimaterial with modulus contrast 1e3 and 1e6 and a
/// density contrast (soft: `nu = 0.45`, 1000 kg/m^3; stiff: `nu = -0.3`, 8000 kg/m^3),
/// layered and alternating; stiff couples (`beta = 3`). Measured 0.69-0.79.
#[test]
fn estimate_against_exact_heterogeneous() {
    fn run<D: Setup>(kind: usize, sides: Real, mode: StressMode) {
        let scene = specimen::<D>(kind, sides, 0.0, mode);
        let x: Vec<Real> = scene.packing.positions.iter().map(|p| p.get(0)).collect();
        let mid = x.iter().sum::<Real>() / x.len() as Real;
        for contrast in [1e3, 1e6] {
            let soft = IsotropicElastic::new(70e9 / contrast, 0.45, 1000.0).unwrap();
            let stiff = IsotropicElastic::new(70e9, -0.3, 8000.0).unwrap();
            let (r, _) = ratio(
                &scene,
                vec![soft, stiff],
                |a| (x[a] > mid) as u16,
                [1.0, 1.0],
            );
            eprintln!("{kind} {mode:?} layered contrast {contrast:e}: {r:.3}");
            assert!(
                r > RATIO.0 && r < RATIO.1,
                "layered, contrast {contrast}: {r}"
            );
            let (r, _) = ratio(&scene, vec![soft, stiff], |a| (a % 2) as u16, [1.0, 1.0]);
            eprintln!("{kind} {mode:?} alternating contrast {contrast:e}: {r:.3}");
            assert!(
                r > RATIO.0 && r < RATIO.1,
                "alternating, contrast {contrast}: {r}"
            );
        }
        let m = IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap();
        let (r, _) = ratio(&scene, vec![m], |_| 0, [3.0, 3.0]);
        eprintln!("{kind} {mode:?} couples x3: {r:.3}");
        assert!(r > RATIO.0 && r < RATIO.1, "stiff couples: {r}");
    }
    run::<D3>(1, 3.5, StressMode::ThreeD);
    run::<D3>(0, 3.5, StressMode::ThreeD);
    run::<D2>(1, 7.0, StressMode::PlaneStrain);
}

/// The exact step is the stability limit of the explicit solver itself: from a random
/// state, 0.97 of it keeps the energy bounded over 3000 steps, 1.05 of it lets the
/// energy grow by orders of magnitude within them.
#[test]
fn exact_step_is_the_stability_limit() {
    fn growth<D: Setup>(scene: &Scene<D>, dt: Real) -> Real {
        let mut cfg = scene.config();
        cfg.dt = dt;
        cfg.check_every = 0;
        cfg.mean_stress = mca_core::solver::MeanStressScheme::Converged {
            tol: 1e-12,
            max_sweeps: 2000,
        };
        let mut s = scene.elastic(cfg);
        let mut rng = Rng::new(7);
        Motion {
            v_rand: 1e-3 * scene.cp,
            w_rand: 1e-3 * scene.cp / scene.d,
            v_rigid: 0.0,
            omega: 0.0,
        }
        .apply(&mut s, &mut rng);
        let e0 = s.energy_balance();
        let mut worst: Real = 1.0;
        for _ in 0..3000 {
            s.advance().unwrap();
            let e = s.energy_balance();
            if !e.is_finite() {
                return Real::INFINITY;
            }
            worst = worst.max(e.abs() / e0);
        }
        worst
    }
    fn run<D: Setup>(kind: usize, sides: Real, mode: StressMode) {
        let scene = specimen::<D>(kind, sides, 0.0, mode);
        let exact = critical_time_step(
            &scene.packing,
            &LinearElastic::single(scene.material),
            &Never,
            scene.config(),
        )
        .unwrap();
        let below = growth(&scene, 0.97 * exact.dt_crit);
        let above = growth(&scene, 1.05 * exact.dt_crit);
        eprintln!("{kind} {mode:?}: E/E0 max {below:.3} at 0.97, {above:.3e} at 1.05");
        assert!(
            below < 2.0,
            "energy grew {below} times below the critical step"
        );
        assert!(
            above > 1e3,
            "energy grew only {above} times above the critical step"
        );
    }
    run::<D3>(0, 3.5, StressMode::ThreeD);
    run::<D2>(1, 7.0, StressMode::PlaneStrain);
}
