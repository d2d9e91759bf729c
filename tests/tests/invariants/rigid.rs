//! Formulation 11, item 5: zero stress under a rigid motion.
//!
//! An unstressed body is driven kinematically along an exact rigid motion (random
//! translation and a finite rotation by 90 degrees about a random axis, positions set
//! exactly each step, every automaton spinning at the body rate). Distances are computed
//! from positions, so `dr = 0` up to the rounding of the positions. The tangential
//! sliding of a step is the chord error of the driven positions against the spin
//! acting on the mid-step normal: the chord of a rotation by `theta = omega dt` is
//! `2 r sin(theta / 2) k x n_mid`, so the sliding is at most
//! `r (theta - 2 sin(theta / 2)) = r theta^3 / 24` (formulation 11.5 quotes the looser
//! `r (theta - sin theta)`), and the relative rotation is exactly zero. The specific
//! forces may therefore grow by at most `(theta - 2 sin(theta / 2)) r / C` per step
//! plus round-off, and the average stresses stay at that level over the whole
//! rotation. (With the end-of-step normal in the spin term, a rotation about an axis
//! oblique to a pair slides it by `O(theta^2) r` per step; this test caught that.)

use crate::support::*;
use mca_core::material::StressMode;
use mca_core::math::{Real, SymTensor, VectorSpace};

/// Steps of the 90-degree rotation (`theta = 7.9e-3` rad a step: the chord error is
/// `theta^3 / 24 = 2e-8` of the strain a step, `4e-6` after the quarter turn).
const STEPS: u64 = 200;

fn check_rigid<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    let scene = Scene::<D>::new(case, mode);
    let mut s = scene.elastic(scene.config());
    make_kinematic(&mut s);
    let mut rng = Rng::new(case.seed);
    let axis = rng.axis::<D>();
    let theta = 0.5 * std::f64::consts::PI / STEPS as Real;
    let omega = theta / scene.dt;
    // Translation of up to 10 d over the run.
    let velocity = rng.vector::<D>() * (10.0 * scene.d / (STEPS as Real * scene.dt));
    let mut drive = RigidDrive::new(&s, axis, omega, velocity);
    let two_g = s.split_constants()[0].two_g;
    let c = s.split_constants()[0].c;
    // Per step: the chord error in the tangential law, and in the normal law the
    // rounding of `r` from positions of magnitude up to `x_max` (a few ulps of `x_max`)
    // times the pair stiffness `1 / C = 2G / r0`, amplified by the pivot coupling
    // `1 / (1 - |c|)` at most (converged pivot, |c| < 1 for these materials).
    let x_max = (max_abs::<D>(&s.automata.pos) + 20.0 * scene.d) / scene.d;
    let per_step = two_g
        * ((theta - 2.0 * (0.5 * theta).sin()) + 16.0 * EPS * x_max / (1.0 - c.abs()).max(0.1));
    let weights = stress_weights(&scene.packing);
    let w_max = weights.iter().cloned().fold(0.0, Real::max);
    let mut worst: Real = 0.0;
    for n in 1..=STEPS {
        drive.step(&mut s)?;
        let bound = per_step * n as Real;
        for k in 0..s.pairs.len() {
            let f = s.pairs.sigma[k].abs().max(s.pairs.tau[k].norm());
            worst = worst.max(f / (two_g * n as Real));
            prop_assert!(
                f <= bound,
                "step {}: pair {} carries {:e} Pa (bound {:e} Pa; sigma {:e}, |tau| {:e})",
                n,
                k,
                f,
                bound,
                s.pairs.sigma[k],
                s.pairs.tau[k].norm()
            );
            prop_assert!(
                s.pairs.couple[k].norm() == 0.0,
                "step {n}: pair {k} couple {:e} under a common spin",
                s.pairs.couple[k].norm()
            );
        }
        for i in 0..s.automata.owned {
            let sn = s.stress_of(i).norm();
            // |sym(n (x) f)|_F <= |f| for each pair, weighted by S q0 / Omega;
            // sqrt(2) for the two components of f.
            prop_assert!(
                sn <= 2f64.sqrt() * w_max * bound,
                "step {n}: automaton {i} stress norm {sn:e} Pa (bound {:e})",
                2f64.sqrt() * w_max * bound
            );
        }
    }
    // The positions followed the exact motion.
    let rot = drive.rotation(STEPS, scene.dt);
    let err = drive.position_error(&s, &rot);
    prop_assert!(
        err <= 1e-12 * x_max * scene.d,
        "position error {err:e} m after the quarter turn"
    );
    report("rigid motion: max specific force / (2G n)", worst);
    Ok(())
}

invariant!(rigid_motion, check_rigid, 12);
