//! Issue acceptance: after every step every automaton's equivalent stress is at most its
//! current yield stress, plus a stated tolerance, under random tension, compression and
//! shear of yielding specimens in 3D and plane strain.
//!
//! Tolerance: the automaton stress is recomputed from the pair forces after the
//! consistent return (formulation 6.3 iterated to consistency, `mca_core::solver`'s
//! plastic module): the corrector stops when every automaton's gathered deviator has
//! the magnitude of its own radial return within the relative tolerance
//! `PlasticIteration::tol` (default 1e-6), i.e. `sigma_int <= sigma_y (1 + tol)` for
//! every yielding automaton. The test's own recomputation (`von_mises()` of the
//! gathered tensor against `yield_stress` of the state) agrees with the corrector's
//! residual to round-off, allowed for by `1e-12`. A step that hit the pass cap without
//! converging would fail the test. With the iteration disabled (`max_passes = 1`, the
//! single corrector pass of 6.3) the excess is 2-5 % (measured: 3D up to 3.0e-2, plane
//! strain up to 5.2e-2); `single_corrector_pass_leaves_the_surface` keeps that
//! contrast checked.

use mca_core::material::{IsotropicElastic, StressMode};
use mca_core::math::{Dim, SymTensor, D2, D3};
use mca_core::packing::Packing;
use mca_core::response::ResponseFunction;
use mca_core::solver::{PlasticIteration, Profile, VelocityBc};
use mca_lattice::{Fcc, Hexagonal, Shape, SpecimenBuilder};
use mca_models::plastic::{HardeningSlope, LinearHardening, VonMisesWilkins};
use mca_tests::{damped_solver, end_layers};
use proptest::prelude::*;

/// Largest accepted `(sigma_vm - sigma_y) / sigma_y` of any automaton after any step:
/// the corrector's tolerance plus round-off.
fn tol() -> f64 {
    PlasticIteration::default().tol + 1e-12
}

type Model = VonMisesWilkins<LinearHardening>;

/// The largest relative excess of the equivalent stress over the yield stress over
/// `steps` steps with the top pulled (or pushed) at `vy` and sheared at `vx` (m/s).
fn worst_excess<D: Dim>(
    packing: &Packing<D>,
    model: Model,
    mode: StressMode,
    vy: f64,
    vx: f64,
    steps: u64,
) -> (f64, f64) {
    worst_excess_with(
        packing,
        model,
        mode,
        vy,
        vx,
        steps,
        PlasticIteration::default(),
    )
}

fn worst_excess_with<D: Dim>(
    packing: &Packing<D>,
    model: Model,
    mode: StressMode,
    vy: f64,
    vx: f64,
    steps: u64,
    plastic: PlasticIteration,
) -> (f64, f64) {
    let mut s = damped_solver(packing, model, mode);
    s.config.plastic = plastic;
    let (bottom, top) = end_layers(packing);
    let dt = s.config.dt;
    let ramp = |v: f64| Some(Profile::Table(vec![[0.0, 0.0], [50.0 * dt, v]]));
    let fixed: Vec<Option<Profile>> = (0..D::N).map(|_| Some(Profile::Constant(0.0))).collect();
    let mut moving: Vec<Option<Profile>> = (0..D::N).map(|_| None).collect();
    moving[0] = ramp(vx);
    moving[1] = ramp(vy);
    s.add_velocity_bc(VelocityBc {
        name: "bottom".into(),
        group: bottom,
        components: fixed,
        fix_rotation: false,
    })
    .unwrap();
    s.add_velocity_bc(VelocityBc {
        name: "top".into(),
        group: top,
        components: moving,
        fix_rotation: false,
    })
    .unwrap();
    let (mut worst, mut eps_p): (f64, f64) = (0.0, 0.0);
    for _ in 0..steps {
        s.advance().unwrap();
        for a in 0..s.automata.owned {
            let st = &s.automata.state[a];
            let sy = <Model as ResponseFunction<D>>::yield_stress(
                &s.response,
                s.automata.material[a],
                st,
            )
            .unwrap();
            let vm = s.stress_of(a).von_mises();
            worst = worst.max((vm - sy) / sy);
            eps_p = eps_p.max(st.eps_p);
        }
    }
    let t = &s.timers;
    eprintln!(
        "passes: {:.2} per plastic step ({} steps), max {}",
        t.plastic_passes as f64 / t.plastic_steps.max(1) as f64,
        t.plastic_steps,
        t.max_plastic_passes
    );
    (worst, eps_p)
}

fn model(young: f64, sy: f64, h: f64) -> Model {
    let el = IsotropicElastic::new(young, 0.3, 2700.0).unwrap();
    VonMisesWilkins::single(
        el,
        LinearHardening::new(sy, HardeningSlope::Plastic(h), &el).unwrap(),
    )
    .unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]

    #[test]
    fn equivalent_stress_stays_on_or_inside_the_yield_surface_3d(
        sy in 50e6..200e6f64, h in 0.0..20e9f64, theta in 0.0..std::f64::consts::TAU,
    ) {
        // Top velocity: about five yield strains over the run, in a random direction of
        // the x-y plane (tension, compression, shear and mixes).
        let v = 6.0 * sy / 100e6;
        let (vy, vx) = (v * theta.cos(), v * theta.sin());
        let fcc = Fcc::new(1e-3).unwrap();
        let p = SpecimenBuilder::<D3>::new(&fcc, Shape::cuboid([0.0; 3].into(), [4e-3, 6e-3, 4e-3].into()))
            .build()
            .unwrap();
        let (worst, eps_p) = worst_excess(&p, model(70e9, sy, h), StressMode::ThreeD, vy, vx, 400);
        eprintln!("3d: worst excess {worst:.3e}, max eps_p {eps_p:.2e}");
        prop_assert!(eps_p > 0.0, "the specimen did not yield");
        prop_assert!(worst <= tol(), "sigma_vm exceeds sigma_y by {worst:e} (relative)");
    }

    #[test]
    fn equivalent_stress_stays_on_or_inside_the_yield_surface_plane_strain(
        sy in 50e6..200e6f64, h in 0.0..20e9f64, theta in 0.0..std::f64::consts::TAU,
    ) {
        // Top velocity: about five yield strains over the run, in a random direction of
        // the x-y plane (tension, compression, shear and mixes).
        let v = 6.0 * sy / 100e6;
        let (vy, vx) = (v * theta.cos(), v * theta.sin());
        let hex = Hexagonal::new(1e-3, 1e-3).unwrap();
        let p = SpecimenBuilder::<D2>::new(&hex, Shape::cuboid([0.0; 2].into(), [6e-3, 8e-3].into()))
            .build()
            .unwrap();
        let (worst, eps_p) = worst_excess(&p, model(70e9, sy, h), StressMode::PlaneStrain, vy, vx, 400);
        eprintln!("pe: worst excess {worst:.3e}, max eps_p {eps_p:.2e}");
        prop_assert!(eps_p > 0.0, "the specimen did not yield");
        prop_assert!(worst <= tol(), "sigma_vm exceeds sigma_y by {worst:e} (relative)");
    }
}

/// With one corrector pass (the iteration disabled) a perfectly plastic 3D specimen and
/// a plane-strain one end far outside the tolerance of the consistent return.
#[test]
fn single_corrector_pass_leaves_the_surface() {
    let one = PlasticIteration {
        max_passes: 1,
        ..PlasticIteration::default()
    };
    let fcc = Fcc::new(1e-3).unwrap();
    let p3 = SpecimenBuilder::<D3>::new(
        &fcc,
        Shape::cuboid([0.0; 3].into(), [4e-3, 6e-3, 4e-3].into()),
    )
    .build()
    .unwrap();
    let hex = Hexagonal::new(1e-3, 1e-3).unwrap();
    let p2 = SpecimenBuilder::<D2>::new(&hex, Shape::cuboid([0.0; 2].into(), [6e-3, 8e-3].into()))
        .build()
        .unwrap();
    let m = || model(70e9, 100e6, 0.0);
    let (w3, _) = worst_excess_with(&p3, m(), StressMode::ThreeD, 6.0, 0.0, 400, one);
    let (w2, _) = worst_excess_with(&p2, m(), StressMode::PlaneStrain, 6.0, 0.0, 400, one);
    let (c3, _) = worst_excess(&p3, m(), StressMode::ThreeD, 6.0, 0.0, 400);
    let (c2, _) = worst_excess(&p2, m(), StressMode::PlaneStrain, 6.0, 0.0, 400);
    eprintln!("one pass: excess 3d {w3:.3e}, pe {w2:.3e}; consistent: 3d {c3:.3e}, pe {c2:.3e}");
    assert!(w3 > 1e3 * tol() && w2 > 1e3 * tol(), "{w3:e} {w2:e}");
    assert!(c3 <= tol() && c2 <= tol(), "{c3:e} {c2:e}");
}

/// Newton's third law through the consistent return: a free, undamped 3D block with
/// random velocities and spins and a low yield stress flows plastically while its
/// linear momentum stays at its initial value to round-off (one shared force per pair
/// in every corrector pass).
#[test]
fn yielding_free_block_keeps_its_momentum() {
    use mca_core::solver::{Solver, SolverConfig};
    use mca_core::switching::Never;
    let fcc = Fcc::new(1e-3).unwrap();
    let p = SpecimenBuilder::<D3>::new(&fcc, Shape::cuboid([0.0; 3].into(), [5e-3; 3].into()))
        .build()
        .unwrap();
    let m = model(70e9, 5e6, 1e9);
    let probe = Solver::new(
        &p,
        m.clone(),
        Never,
        SolverConfig::new(StressMode::ThreeD, 1e-9),
    )
    .unwrap();
    let cfg = SolverConfig::new(StressMode::ThreeD, 0.5 * probe.stable_time_step());
    let mut s = Solver::new(&p, m, Never, cfg).unwrap();
    let mut seed = 7u64;
    let mut rnd = || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    for a in 0..s.automata.owned {
        s.automata.vel[a] = D3::vector(&[rnd(), rnd(), rnd()]) * 2.0;
        s.automata.angvel[a] = D3::vector(&[rnd(), rnd(), rnd()]) * 2e3;
    }
    let p0 = s.momentum();
    let mut worst: f64 = 0.0;
    for _ in 0..100 {
        s.advance().unwrap();
        let scale: f64 = (0..s.automata.owned)
            .map(|a| s.automata.mass[a] * s.automata.vel[a].norm())
            .sum();
        worst = worst.max((s.momentum() - p0).norm() / scale);
    }
    let eps_p = s
        .automata
        .state
        .iter()
        .map(|st| st.eps_p)
        .fold(0.0, f64::max);
    let t = &s.timers;
    eprintln!(
        "free block: |P - P0| / sum m|v| <= {worst:.2e}, max eps_p {eps_p:.2e}, \
         {} yielding steps, {} passes",
        t.plastic_steps, t.plastic_passes
    );
    assert!(
        eps_p > 0.0 && t.plastic_steps > 10,
        "the block did not yield"
    );
    assert!(worst < 1e-12, "momentum drifts by {worst:e}");
}
