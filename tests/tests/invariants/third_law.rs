//! Formulation 7.1 and 11, item 14: Newton's third law per pair. Each pair stores one
//! normal and one tangential specific force and one couple and gives `i` the force `f`,
//! `j` the force `-f`, and torques whose sum is `-r n x f` (lever arms `q_ij + q_ji =
//! r_ij`, couples `+m` and `-m`), so after any step the internal forces sum to zero
//! and `sum_i (x_i x F_i + T_i) = 0`, to round-off.

use crate::support::*;
use mca_core::material::StressMode;
use mca_core::math::{Real, VectorSpace};

/// Steps checked after the random start.
const STEPS: u64 = 8;

/// Round-off bound relative to the sum of the magnitudes of all pair forces (each pair
/// counted twice, once per side), resp. of all their moments: each automaton's force
/// is a sum of at most 12 pair terms and the total adds a few hundred automata, so the
/// error is at most about `(12 + log2 n) eps` of that scale in the worst case (measured
/// ~1e-17). A pair force applied to one side only, or with a wrong sign or lever arm
/// on one side, gives an error of order 1 / (number of pairs) = 1e-3 at least.
const TOL: Real = 64.0 * EPS;

fn check_third_law<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    let scene = Scene::<D>::new(case, mode);
    let mut s = scene.elastic(scene.config());
    let mut rng = Rng::new(case.seed);
    // Random state: positions jittered by up to 1e-3 d (pairs stretched, sheared and
    // bent in the first step), random velocities and spins, rigid drift and rotation.
    for i in 0..s.automata.owned {
        let dx = rng.vector::<D>() * (1e-3 * scene.d);
        s.automata.pos[i] += dx;
    }
    Motion::typical(&scene, 100).apply(&mut s, &mut rng);
    let mut worst: [Real; 2] = [0.0; 2];
    for n in 1..=STEPS {
        advance(&mut s)?;
        let a = &s.automata;
        let p = &s.pairs;
        let mut force = D::Vector::zero();
        let mut moment = D::AngVector::zero();
        for i in 0..a.owned {
            force += a.force[i];
            moment += D::cross(&a.pos[i], &a.force[i]) + a.torque[i];
        }
        // Round-off scales from the pair values.
        let (mut f_scale, mut m_scale) = (0.0, 0.0);
        for k in 0..p.len() {
            let [i, j] = p.ij[k];
            let f = (p.normal[k] * p.sigma[k] + p.tau[k]) * p.constants(k).area;
            let fm = f.norm();
            f_scale += 2.0 * fm;
            m_scale += fm * (a.pos[i as usize].norm() + a.pos[j as usize].norm())
                + p.dist[k] * p.tau[k].norm() * p.constants(k).area
                + 2.0 * p.couple[k].norm();
        }
        prop_assert!(
            f_scale > 0.0 && m_scale > 0.0,
            "no pair force after step {n}"
        );
        let ef = force.norm() / f_scale;
        let em = moment.norm() / m_scale;
        worst = [worst[0].max(ef), worst[1].max(em)];
        prop_assert!(
            ef <= TOL,
            "step {}: |sum F| = {:e} of sum |f| = {:e} (relative {:e})",
            n,
            force.norm(),
            f_scale,
            ef
        );
        prop_assert!(
            em <= TOL,
            "step {}: |sum x x F + T| = {:e} of {:e} (relative {:e})",
            n,
            moment.norm(),
            m_scale,
            em
        );
    }
    report("third law: force", worst[0]);
    report("third law: moment", worst[1]);
    Ok(())
}

invariant!(third_law, check_third_law, 24);
