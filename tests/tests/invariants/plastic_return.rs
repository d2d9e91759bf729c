//! The consistent plastic return (formulation 6.3) on violent states: random specimens
//! (every lattice, 2D plane strain and 3D, Poisson's ratios from -0.5 to 0.45) with the
//! random velocities and spins of [`Motion::typical`], whose stresses reach about
//! `1e-2 E`, under von Mises plasticity with linear hardening.
//!
//! * At a yield stress of `1e-3 E` (trial stresses up to about ten times yield) every
//!   step's return converges.
//! * At `1e-4 E` (up to about a hundred times yield) no return diverges. Before the side
//!   pivot was relaxed (`relaxed_pivot` in the solver) most of these cases diverged in
//!   their first step. Steps may stop unconverged here, at automata on edges and
//!   corners (residuals up to 0.068; up to 0.85 before the side pivot was lowered where
//!   its own part `p_3 dev F` exceeded the yield surface, `surface_pivot`).
//!
//! The cases are a fixed sample, so the test does not depend on the run.

use crate::support::*;
use mca_core::error::Error;
use mca_core::material::StressMode;
use mca_core::math::{Real, D2, D3};
use mca_core::solver::Timers;

/// Cases of each dimension.
const CASES: usize = 8;

/// Steps per case.
const STEPS: u64 = 10;

/// A random case: parameters uniform over the ranges of the property tests' cases.
fn sample(rng: &mut Rng, two_d: bool) -> Case {
    let (s0, s1) = if two_d { (4.0, 16.0) } else { (3.0, 8.0) };
    let mut u = || 0.5 * (rng.uniform() + 1.0);
    Case {
        kind: (u() * if two_d { 2.0 } else { 3.0 }) as usize,
        spacing: 10f64.powf(-4.0 + 2.0 * u()),
        thickness: 0.2 + 2.8 * u(),
        sides: [
            s0 + (s1 - s0) * u(),
            s0 + (s1 - s0) * u(),
            s0 + (s1 - s0) * u(),
        ],
        corner: [0.0; 3],
        angles: [360.0 * u() - 180.0, 180.0 * u() - 90.0, 360.0 * u() - 180.0],
        young: 10f64.powf(9.0 + 2.7 * u()),
        poisson: -0.499 + 0.949 * u(),
        density: 1e3 + 1.9e4 * u(),
        seed: rng.next_u64(),
    }
}

/// Runs `case` `STEPS` steps with a yield stress of `ratio` E; the timers, or the error.
fn run<D: Setup>(case: &Case, mode: StressMode, ratio: Real) -> Result<Timers, Error> {
    let sc = Scene::<D>::new(case, mode);
    let mut cfg = sc.config();
    cfg.plastic.max_passes = 200;
    cfg.plastic.tol = 1e-8;
    let mut s = violent_plastic(&sc, case.seed, ratio, cfg);
    for _ in 0..STEPS {
        s.advance()?;
    }
    Ok(s.timers)
}

/// All cases at a yield stress of `ratio` E: `(unconverged steps, passes per yielding
/// step, largest residual of an unconverged step)`; panics on any error (a diverging
/// return among them), or when fewer than three quarters of the cases yield (the return
/// would not be tested).
fn run_all(ratio: Real) -> (u64, Real, Real) {
    let mut rng = Rng::new(12345);
    let (mut unconverged, mut steps, mut passes, mut yielding) = (0, 0, 0, 0);
    let mut worst: Real = 0.0;
    for c in 0..2 * CASES {
        let two_d = c % 2 == 0;
        let case = sample(&mut rng, two_d);
        let t = if two_d {
            run::<D2>(&case, StressMode::PlaneStrain, ratio)
        } else {
            run::<D3>(&case, StressMode::ThreeD, ratio)
        }
        .unwrap_or_else(|e| panic!("yield stress {ratio:e} E, {case:?}: {e}"));
        yielding += usize::from(t.plastic_steps > 0);
        unconverged += t.plastic_unconverged;
        worst = worst.max(t.plastic_worst_residual);
        steps += t.plastic_steps;
        passes += t.plastic_passes;
    }
    assert!(
        4 * yielding >= 3 * 2 * CASES,
        "{yielding} of {} cases yield at {ratio:e} E",
        2 * CASES
    );
    (unconverged, passes as Real / steps as Real, worst)
}

#[test]
fn the_plastic_return_converges_ten_times_beyond_yield() {
    let (unconverged, passes, _) = run_all(1e-3);
    report("return at 1e-3 E: passes per yielding step", passes);
    assert_eq!(unconverged, 0, "unconverged steps at 1e-3 E");
}

/// `run_all` fails on the first error, which a diverging return is.
#[test]
fn the_plastic_return_does_not_diverge_a_hundred_times_beyond_yield() {
    let (unconverged, passes, worst) = run_all(1e-4);
    report("return at 1e-4 E: passes per yielding step", passes);
    report("return at 1e-4 E: unconverged steps", unconverged as Real);
    report(
        "return at 1e-4 E: largest residual of an unconverged step",
        worst,
    );
}
