//! Issue acceptance: after every step every automaton's equivalent stress is at most its
//! current yield stress, plus a stated tolerance, under random tension, compression and
//! shear of yielding specimens in 3D, plane strain and plane stress.
//!
//! Tolerance: the automaton stress is recomputed from the pair forces after the
//! consistent return (formulation 6.3 iterated to consistency, `mca_core::solver`'s
//! plastic module): the corrector stops when every automaton's gathered deviator has
//! the magnitude of its own radial return within the relative tolerance
//! `PlasticIteration::tol` (default 1e-5), i.e. `sigma_int <= sigma_y (1 + tol)` for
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
use mca_core::solver::{PlasticIteration, Profile, Solver, VelocityBc};
use mca_core::switching::Never;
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
    let mut s = loaded(packing, model, mode, vy, vx, plastic);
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

/// A damped solver of `packing` with its bottom layer fixed and its top layer pulled
/// (or pushed) at `vy` and sheared at `vx` (m/s), both ramped up over 50 steps.
fn loaded<D: Dim>(
    packing: &Packing<D>,
    model: Model,
    mode: StressMode,
    vy: f64,
    vx: f64,
    plastic: PlasticIteration,
) -> Solver<D, Model, Never> {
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
    s
}

/// The 4 x 6 x 4 mm FCC block (spacing 1 mm) of the 3D cases.
fn fcc_block() -> Packing<D3> {
    let fcc = Fcc::new(1e-3).unwrap();
    SpecimenBuilder::<D3>::new(
        &fcc,
        Shape::cuboid([0.0; 3].into(), [4e-3, 6e-3, 4e-3].into()),
    )
    .build()
    .unwrap()
}

fn model(young: f64, sy: f64, h: f64) -> Model {
    let el = IsotropicElastic::new(young, 0.3, 2700.0).unwrap();
    VonMisesWilkins::single(
        el,
        LinearHardening::new(sy, HardeningSlope::Plastic(h), &el).unwrap(),
    )
    .unwrap()
}

/// A 6 x 8 mm hexagonal plate (spacing 1 mm) in `mode`, its top moved by about five
/// yield strains over the run in the direction `theta` of the x-y plane (tension,
/// compression, shear and mixes): it yields, and no automaton leaves the surface.
fn hex_plate_stays_on_the_surface(
    mode: StressMode,
    sy: f64,
    h: f64,
    theta: f64,
) -> Result<(), TestCaseError> {
    let v = 6.0 * sy / 100e6;
    let (vy, vx) = (v * theta.cos(), v * theta.sin());
    let hex = Hexagonal::new(1e-3, 1e-3).unwrap();
    let p = SpecimenBuilder::<D2>::new(&hex, Shape::cuboid([0.0; 2].into(), [6e-3, 8e-3].into()))
        .build()
        .unwrap();
    let (worst, eps_p) = worst_excess(&p, model(70e9, sy, h), mode, vy, vx, 400);
    eprintln!(
        "{}: worst excess {worst:.3e}, max eps_p {eps_p:.2e}",
        mode.name()
    );
    prop_assert!(eps_p > 0.0, "the specimen did not yield");
    prop_assert!(
        worst <= tol(),
        "sigma_vm exceeds sigma_y by {worst:e} (relative)"
    );
    Ok(())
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
        let p = fcc_block();
        let (worst, eps_p) = worst_excess(&p, model(70e9, sy, h), StressMode::ThreeD, vy, vx, 400);
        eprintln!("3d: worst excess {worst:.3e}, max eps_p {eps_p:.2e}");
        prop_assert!(eps_p > 0.0, "the specimen did not yield");
        prop_assert!(worst <= tol(), "sigma_vm exceeds sigma_y by {worst:e} (relative)");
    }

    #[test]
    fn equivalent_stress_stays_on_or_inside_the_yield_surface_plane_strain(
        sy in 50e6..200e6f64, h in 0.0..20e9f64, theta in 0.0..std::f64::consts::TAU,
    ) {
        hex_plate_stays_on_the_surface(StressMode::PlaneStrain, sy, h, theta)?;
    }

    /// Plane stress (formulation 6.5): the plane-stress return keeps `sigma_zz = 0`, and
    /// the equivalent stress of the in-plane state stays on the surface as in plane
    /// strain. A radial return of the 3D deviator would leave the in-plane state up to
    /// `p_3 (1 - M)` off it.
    #[test]
    fn equivalent_stress_stays_on_or_inside_the_yield_surface_plane_stress(
        sy in 50e6..200e6f64, h in 0.0..20e9f64, theta in 0.0..std::f64::consts::TAU,
    ) {
        hex_plate_stays_on_the_surface(StressMode::PlaneStress, sy, h, theta)?;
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
    let p3 = fcc_block();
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

/// The predicted start of the corrector (`PlasticIteration::predict`) moves where the
/// iteration starts, not where it ends: a 3D block pulled into plastic flow for 400
/// steps, converged to `tol = 1e-9` with and without the prediction, ends with the
/// same equivalent stresses and plastic strains to 1e-8 (relative), and the
/// prediction saves passes.
#[test]
fn predicted_start_keeps_the_converged_state_and_saves_passes() {
    let p = fcc_block();
    let run = |predict: bool| {
        let plastic = PlasticIteration {
            tol: 1e-9,
            predict,
            ..PlasticIteration::default()
        };
        let mut s = loaded(
            &p,
            model(70e9, 100e6, 2e9),
            StressMode::ThreeD,
            6.0,
            0.0,
            plastic,
        );
        for _ in 0..400 {
            s.advance().unwrap();
        }
        let vm: Vec<f64> = (0..s.automata.owned)
            .map(|a| s.stress_of(a).von_mises())
            .collect();
        let eps_p: Vec<f64> = s.automata.state.iter().map(|st| st.eps_p).collect();
        let t = &s.timers;
        (
            vm,
            eps_p,
            t.plastic_passes,
            t.plastic_steps,
            t.max_plastic_passes,
        )
    };
    let (vm_a, ep_a, passes_a, steps_a, max_a) = run(true);
    let (vm_b, ep_b, passes_b, steps_b, max_b) = run(false);
    let worst = |a: &[f64], b: &[f64]| {
        let scale = b.iter().fold(0.0, |m: f64, x| m.max(x.abs()));
        a.iter()
            .zip(b)
            .fold(0.0, |m: f64, (x, y)| m.max((x - y).abs()))
            / scale
    };
    let (d_vm, d_ep) = (worst(&vm_a, &vm_b), worst(&ep_a, &ep_b));
    eprintln!(
        "predicted: {passes_a} passes in {steps_a} yielding steps (max {max_a}); \
         from M_0: {passes_b} in {steps_b} (max {max_b}); \
         difference: sigma_vm {d_vm:.2e}, eps_p {d_ep:.2e}"
    );
    assert!(
        steps_b > 100,
        "the block hardly yielded: {steps_b} yielding steps"
    );
    assert!(max_a < 50 && max_b < 50, "a step hit the pass cap");
    assert!(d_vm <= 1e-8 && d_ep <= 1e-8, "{d_vm:e} {d_ep:e}");
    assert!(
        (passes_a as f64) < 0.8 * passes_b as f64,
        "{passes_a} against {passes_b} passes"
    );
}

/// Newton's third law through the consistent return: a free, undamped 3D block with
/// random velocities and spins and a low yield stress flows plastically while its
/// linear momentum stays at its initial value to round-off (one shared force per pair
/// in every corrector pass).
#[test]
fn yielding_free_block_keeps_its_momentum() {
    use mca_core::solver::SolverConfig;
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
