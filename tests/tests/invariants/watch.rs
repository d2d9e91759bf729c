//! The blow-up watch of the solver (`Solver::check_watch`): it stops a run above the
//! stability limit, with too much overlap or with non-finite values, names the step,
//! the automaton and the likely cause, and never stops a correct run. A consistent
//! plastic return that diverges stops the step it diverges in.

use crate::support::*;
use mca_core::error::Error;
use mca_core::material::StressMode;
use mca_core::math::{Real, VectorSpace, D2, D3};
use mca_core::solver::critical_time_step;
use mca_core::switching::Never;
use mca_models::LinearElastic;

fn scene<D: Setup>(kind: usize, sides: Real, mode: StressMode) -> Scene<D> {
    let case = Case {
        kind,
        spacing: 1e-3,
        thickness: 1.0,
        sides: [sides; 3],
        corner: [0.0; 3],
        angles: [10.0, 20.0, 30.0],
        young: 70e9,
        poisson: 0.3,
        density: 2700.0,
        seed: 3,
    };
    Scene::<D>::new(&case, mode)
}

/// Runs `steps` steps at `dt` from a random state; the first error, if any.
fn run<D: Setup>(scene: &Scene<D>, dt: Real, steps: u64) -> Option<(u64, Error)> {
    let mut cfg = scene.config();
    cfg.dt = dt;
    cfg.check_every = 10;
    let mut s = scene.elastic(cfg);
    Motion {
        v_rand: 1e-3 * scene.cp,
        w_rand: 1e-3 * scene.cp / scene.d,
        v_rigid: 1e-3 * scene.cp,
        omega: 0.0,
    }
    .apply(&mut s, &mut Rng::new(5));
    for n in 1..=steps {
        if let Err(e) = s.advance() {
            return Some((n, e));
        }
    }
    None
}

fn above_and_below<D: Setup>(kind: usize, sides: Real, mode: StressMode) {
    let sc = scene::<D>(kind, sides, mode);
    let exact = critical_time_step(
        &sc.packing,
        &LinearElastic::single(sc.material),
        &Never,
        sc.config(),
    )
    .unwrap();
    let est = sc.elastic(sc.config()).stable_time_step();
    // Stable: at the estimate and at 0.95 of the exact step (where the integrator's
    // energy error is largest), no alarm over 5000 steps.
    for dt in [est, 0.95 * exact.dt_crit] {
        if let Some((n, e)) = run(&sc, dt, 5000) {
            panic!("false alarm at dt = {dt:e} s, step {n}: {e}");
        }
    }
    // Unstable: 1.05 of the exact step is stopped by the energy check, before any
    // value becomes non-finite, naming the time step as the cause.
    let (n, e) = run(&sc, 1.05 * exact.dt_crit, 5000).expect("not detected");
    let msg = e.to_string();
    eprintln!("kind {kind} {mode:?}: stopped after {n} steps: {msg}");
    match e {
        Error::Unstable { step, hint, .. } => {
            assert_eq!(step, n);
            assert!(hint.contains("above the stable estimate"), "{hint}");
        }
        other => panic!("expected an energy alarm, got {other}"),
    }
}

#[test]
fn detects_a_time_step_above_the_limit_3d() {
    above_and_below::<D3>(1, 3.5, StressMode::ThreeD);
}

#[test]
fn detects_a_time_step_above_the_limit_2d() {
    above_and_below::<D2>(0, 7.0, StressMode::PlaneStress);
}

#[test]
fn detects_overlap() {
    let sc = scene::<D2>(1, 7.0, StressMode::PlaneStrain);
    let mut s = sc.elastic(sc.config());
    make_kinematic(&mut s);
    s.config.check_every = 1;
    // The automata left of the centre move right, the others left: the pairs across
    // the middle close at 2 v dt a step, and the watch must stop the run when the
    // first of them is compressed by more than half.
    let n = s.automata.owned;
    let c = centroid::<D2>(&s.automata.pos[..n]);
    let v = 0.01 * sc.d / sc.dt;
    for i in 0..n {
        let left = s.automata.pos[i].x < c.x;
        s.automata.vel[i] = D2::from3([if left { v } else { -v }, 0.0, 0.0]);
    }
    let mut stopped = None;
    for k in 1..=100 {
        if let Err(e) = s.advance() {
            stopped = Some((k, e));
            break;
        }
    }
    let (k, e) = stopped.expect("overlap not detected");
    // Pairs across the middle with a normal along x close by 0.02 d a step: 26
    // steps to pass 50 % for the pairs along x, more for oblique ones.
    assert!((25..=40).contains(&k), "stopped after {k} steps: {e}");
    match &e {
        Error::Unstable { automaton, why, .. } => {
            assert!(why.contains("overlap"), "{why}");
            let x = s.automata.pos[*automaton].x;
            assert!(
                (x - c.x).abs() < 2.0 * sc.d,
                "automaton {automaton} at x = {x}"
            );
        }
        other => panic!("expected an overlap alarm, got {other}"),
    }
}

#[test]
fn detects_non_finite_values() {
    let sc = scene::<D3>(0, 3.5, StressMode::ThreeD);
    let mut s = sc.elastic(sc.config());
    s.config.check_every = 1;
    s.automata.vel[0].set(1, Real::NAN);
    match s.advance() {
        Err(Error::NonFinite {
            step,
            automaton,
            quantity,
            ..
        }) => {
            assert_eq!(step, 1);
            // The NaN reaches the neighbours through the pair forces in the same step;
            // the first automaton in index order is reported, with its position.
            assert_eq!(automaton, 0);
            assert_eq!(quantity, "position");
        }
        other => panic!("expected a non-finite alarm, got {other:?}"),
    }
}

/// Plane strain on a square lattice, `nu = -0.24`, von Mises with a yield stress of
/// `1e-6 E`: the random state of [`Motion::typical`] (stresses up to about `1e-2 E`)
/// loads automata up to ten thousand times beyond yield, and within a few steps the
/// iteration of the consistent return (formulation 6.3) diverges (its residual grows
/// past 1 after falling). Without the guard such runs blew up (kinetic energy 1e60 J and
/// more). With `plastic_max_passes` 10 the same state runs on (its unconverged steps
/// counted), and with a yield stress of `1e-3 E` the return converges. (The cases of
/// this test before the relaxed and the surface pivots, `nu = -0.3` at `1e-4 E` and
/// this one at `1e-5 E`, now converge or stop unconverged.)
#[test]
fn detects_a_diverging_plastic_return() {
    const STEPS: u64 = 10;
    let case = Case {
        kind: 0,
        spacing: 0.00036433248615518065,
        thickness: 2.9628331152288916,
        sides: [10.756401706470072, 8.036595134393776, 11.05020409465323],
        corner: [0.0; 3],
        angles: [-10.736765596495474, 57.78641812441853, 123.24168134048472],
        young: 10696952118.300482,
        poisson: -0.2412363601186177,
        density: 14131.715892134369,
        seed: 2331442131273793983,
    };
    let sc = Scene::<D2>::new(&case, StressMode::PlaneStrain);
    let run = |yield_ratio: Real, max_passes: u32| {
        let mut cfg = sc.config();
        cfg.check_every = 1;
        cfg.plastic.max_passes = max_passes;
        let mut s = violent_plastic(&sc, case.seed, yield_ratio, cfg);
        for _ in 0..STEPS {
            s.advance()?;
        }
        Ok::<_, Error>(s.timers)
    };
    match run(1e-6, 200) {
        Err(Error::Unstable { step, why, .. }) => {
            assert!(step <= STEPS);
            assert!(why.contains("plastic return diverged"), "{why}");
        }
        other => panic!("expected a diverging plastic return, got {other:?}"),
    }
    // Ten passes run on; the steps they leave above the tolerance are counted.
    let t = run(1e-6, 10).expect("ten passes run on");
    assert_eq!(t.max_plastic_passes, 10);
    assert!(t.plastic_unconverged > 0 && t.plastic_unconverged <= t.plastic_steps);
    assert!(t.plastic_worst_residual > 1e-5);
    let t = run(1e-3, 50).expect("converges");
    assert!(
        t.max_plastic_passes < 50,
        "{} passes at 1e-3 E",
        t.max_plastic_passes
    );
    assert_eq!(t.plastic_unconverged, 0);
}
