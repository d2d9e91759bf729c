//! Formulation 11, items 1-2: linear and angular momentum of a free, undamped body.
//!
//! Every pair stores one normal and one tangential specific force and one couple and
//! applies them with opposite signs to its two automata, with lever arms summing to the
//! current distance, so each force evaluation has zero net force and zero net moment.
//! Velocity Verlet then conserves `P = sum m v` and `L = sum (x x m v + J omega)`
//! exactly (the drift `x += v dt` adds `dt v x m v = 0` to `L`), and only round-off
//! remains.

use crate::support::*;
use mca_core::material::StressMode;
use mca_core::math::{Real, VectorSpace};

/// Steps per case.
const STEPS: u64 = 300;

/// Round-off budget per step, relative to the momentum scale `sum m |v|`.
///
/// One step adds `sum_i m_i (h / m_i) F_i` twice, where each `F_i` is a sum of at most
/// 12 pair forces and `sum_i F_i` cancels only up to the rounding of those sums; with
/// `|F_i| dt ~ 0.3 m |v| omega_max / c_P ...` of order `m |v|` at this time step, the
/// error is a few tens of `eps` relative per step in the worst case (measured: below
/// `2e-16` per step). A force applied to one side only, or with a wrong sign on one
/// side, changes `P` by order 1 relative in one step.
const TOL_PER_STEP: Real = 50.0 * EPS;

fn check_linear_momentum<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    let scene = Scene::<D>::new(case, mode);
    let mut s = scene.elastic(scene.config());
    let mut rng = Rng::new(case.seed);
    Motion::typical(&scene, STEPS).apply(&mut s, &mut rng);
    let p0 = s.momentum();
    let mut scale = abs_momentum(&s);
    let mut worst: Real = 0.0;
    for n in 1..=STEPS {
        advance(&mut s)?;
        scale = scale.max(abs_momentum(&s));
        let err = (s.momentum() - p0).norm() / scale;
        worst = worst.max(err / n as Real);
        prop_assert!(
            err <= TOL_PER_STEP * n as Real,
            "step {}: |P - P0| / sum m|v| = {:e} (budget {:e}), {} automata",
            n,
            err,
            TOL_PER_STEP * n as Real,
            s.automata.owned
        );
    }
    report("linear momentum / step", worst);
    Ok(())
}

invariant!(linear_momentum, check_linear_momentum, 16);

/// `sum_i (|x_i| m_i |v_i| + J_i |omega_i|)`, the round-off scale of `L`.
fn abs_angular<D: Setup, R, S>(s: &mca_core::solver::Solver<D, R, S>) -> Real
where
    R: mca_core::response::ResponseFunction<D>,
    S: mca_core::switching::SwitchingCriterion<D>,
{
    let a = &s.automata;
    (0..a.owned)
        .map(|i| a.pos[i].norm() * a.mass[i] * a.vel[i].norm() + a.inertia[i] * a.angvel[i].norm())
        .sum()
}

/// Round-off budget per step relative to [`abs_angular`]: as for `P`, plus the rounding
/// of `x_i x F_i` and of the lever arms (`q_ij + q_ji = r_ij` holds up to one rounding).
/// An unbalanced torque (a lever arm not summing to `r`, a couple applied to one side,
/// a spin term missing in the tangential sliding of one side) breaks `L` at order 1.
const TOL_L_PER_STEP: Real = 50.0 * EPS;

fn check_angular_momentum<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    let scene = Scene::<D>::new(case, mode);
    let mut s = scene.elastic(scene.config());
    let mut rng = Rng::new(case.seed);
    Motion::typical(&scene, STEPS).apply(&mut s, &mut rng);
    let l0 = s.angular_momentum();
    let mut scale = abs_angular(&s);
    let mut worst: Real = 0.0;
    for n in 1..=STEPS {
        advance(&mut s)?;
        scale = scale.max(abs_angular(&s));
        let err = (s.angular_momentum() - l0).norm() / scale;
        worst = worst.max(err / n as Real);
        prop_assert!(
            err <= TOL_L_PER_STEP * n as Real,
            "step {}: |L - L0| / scale = {:e} (budget {:e})",
            n,
            err,
            TOL_L_PER_STEP * n as Real
        );
    }
    report("angular momentum / step", worst);
    Ok(())
}

invariant!(angular_momentum, check_angular_momentum, 16);
