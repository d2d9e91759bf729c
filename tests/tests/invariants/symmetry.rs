//! Formulation 5.2 and 11, item 8: the average stress is symmetric at rotational
//! equilibrium without couples, and its skew part equals the net couple with them.
//!
//! The axial vector of the skew part of `sigma_i` is `-(1 / 2 Omega_i) sum_j S q0 n x f`
//! (reference lever arms `q0`, formulation 5.1), while the torque of the pair forces
//! uses the current lever arms `q`: `T_f,i = sum_j S q n x tau`. With the net couple
//! `M_i` and the total torque `T_i = T_f,i + M_i`,
//! `2 Omega_i skew_i - M_i = -T_i + sum_j S (q - q0) n x tau`, so at rotational
//! equilibrium (`T_i = 0`) the skew part is `M_i / (2 Omega_i)` (zero without couples)
//! up to the lever-arm change, a term of the order of the strain (1e-3 here; it
//! vanishes when the current lever arms are used).
//!
//! Without couples in 3D the twist about a pair axis has only the geometric stiffness
//! of the twirl (of the order of the stress over `G`), so the relaxation would take
//! very many steps; the no-couple case is therefore run in 2D, the couple case in 2D
//! and 3D.
//!
//! Set-up: a random kinematic step (random velocities and spins of `1e-3 c_P`) loads
//! the pairs in normal and shear; the translations are then held (zero inverse mass)
//! and the spins relax under viscous damping until every automaton's pair torque is
//! below `1e-9` of the largest torque scale. A wrong lever arm, sign or side in the torque or in the
//! average stress leaves an order-1 skew part at that equilibrium, or no equilibrium
//! of the torque computed here.

use crate::support::*;
use mca_core::material::StressMode;
use mca_core::math::{Real, SymTensor, VectorSpace};
use mca_core::solver::MeanStressScheme;

/// Relaxation step limit.
const MAX_STEPS: u64 = 20_000;

/// Torque residual at which the spins count as in equilibrium, relative to the largest
/// `sum_j (S q |tau| + |m|)` of an automaton. The bound checked includes the residual
/// itself, so this only sets how close to equilibrium the check is made.
const EQUILIBRIUM: Real = 1e-9;

/// A residual below this that no longer moves also counts as equilibrium (see
/// [`STALL_WINDOW`]).
///
/// On the square lattice without couples neighbouring automata can counter-rotate like
/// gears: when `q_i omega_i = -q_j omega_j` on every pair the shear does not change, so a
/// checkerboard pattern of pair torques left by the random load drives this mode against
/// the viscous damping instead of relaxing. The mode is stiff only through the lever-arm
/// differences of the order of the strain, so the residual decays on a time scale far
/// beyond the step limit: measured, it stays at 1.44e-9 from step 3000 to 20000 (changing
/// in the eighth digit) for a square lattice at -45.5 degrees with `nu = 0.43`, while the
/// automata spin at a steady 4.3e-7 rad/s. It is still four orders below the lever-arm
/// term of the bound (of the order of the strain, 1e-3), so the check keeps its power.
const STALLED: Real = 1e-7;

/// Steps over which a residual below [`STALLED`] must change by less than
/// [`STALL_CHANGE`] (relative) to count as stationary.
const STALL_WINDOW: u64 = 1000;

/// Relative change of the residual over [`STALL_WINDOW`] steps below which it is
/// stationary.
const STALL_CHANGE: Real = 1e-6;

fn check_symmetry<D: Setup>(case: &Case, mode: StressMode, couples: bool) -> TestResult {
    let scene = Scene::<D>::new(case, mode);
    let mut cfg = scene.config();
    if !couples {
        cfg.couple_factors = [0.0, 0.0];
    }
    cfg.mean_stress = MeanStressScheme::Converged {
        tol: 1e-12,
        max_sweeps: 2000,
    };
    let mut s = scene.elastic(cfg);
    let n = s.automata.owned;
    for i in 0..n {
        s.automata.inv_mass[i] = 0.0;
    }
    let mut rng = Rng::new(case.seed);
    let v = 1e-3 * scene.cp;
    for i in 0..n {
        s.automata.vel[i] = rng.vector::<D>() * v;
        s.automata.angvel[i] = rng.ang::<D>() * (v / scene.d);
    }
    advance(&mut s)?;
    for i in 0..n {
        s.automata.vel[i] = D::Vector::zero();
    }
    s.config.damping.viscous = 0.2 / scene.dt;
    let mut steps = 0;
    let mut window_start = Real::INFINITY;
    let (torque, couple, slack, top) = loop {
        advance(&mut s)?;
        steps += 1;
        // Pair torques with the current lever arms, their scale, and the lever-arm
        // term `sum_j S |q - q0| |tau|` of each automaton.
        let p = &s.pairs;
        let mut torque = vec![D::AngVector::zero(); n];
        let mut couple = vec![D::AngVector::zero(); n];
        let mut scale = vec![0.0; n];
        let mut slack = vec![0.0; n];
        for k in 0..p.len() {
            let [i, j] = p.ij[k];
            let (i, j) = (i as usize, j as usize);
            let st = p.tau[k] * p.constants(k).area;
            let (qi, qj) = (p.lever[k], p.dist[k] - p.lever[k]);
            torque[i] += D::cross(&(p.normal[k] * qi), &st) + p.couple[k];
            torque[j] += D::cross(&(p.normal[k] * qj), &st) - p.couple[k];
            couple[i] += p.couple[k];
            couple[j] -= p.couple[k];
            scale[i] += qi * st.norm() + p.couple[k].norm();
            scale[j] += qj * st.norm() + p.couple[k].norm();
            slack[i] += (qi - p.constants(k).q0[0]).abs() * st.norm();
            slack[j] += (qj - p.constants(k).q0[1]).abs() * st.norm();
        }
        let top = scale.iter().cloned().fold(0.0, Real::max);
        let worst = (0..n).map(|i| torque[i].norm() / top).fold(0.0, Real::max);
        if worst <= EQUILIBRIUM {
            break (torque, couple, slack, top);
        }
        if steps % STALL_WINDOW == 0 {
            if worst <= STALLED && (worst - window_start).abs() <= STALL_CHANGE * worst {
                break (torque, couple, slack, top);
            }
            window_start = worst;
        }
        prop_assert!(
            steps < MAX_STEPS,
            "no rotational equilibrium after {MAX_STEPS} steps (torque residual {worst:e})"
        );
    };
    let mut rel: Real = 0.0;
    let (stresses, skews) = (s.stresses(), s.skews());
    for i in 0..n {
        let a = &s.automata;
        let skew = skews[i] * (2.0 * a.volume[i]) - couple[i];
        let dev = skew.norm();
        let bound = (torque[i].norm() + slack[i]) * (1.0 + 1e-9) + 1e-13 * top;
        rel = rel.max(skews[i].norm() / stresses[i].norm().max(Real::MIN_POSITIVE));
        prop_assert!(
            dev <= bound,
            "automaton {i}: |2 Omega skew - M| = {dev:e} N m above the lever-arm bound \
             {bound:e} N m (|sigma| = {:e} Pa)",
            stresses[i].norm()
        );
    }
    report("symmetry: relaxation steps", steps as Real);
    report("symmetry: max |skew| / |sigma|", rel);
    Ok(())
}

fn check_without_couples<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    check_symmetry::<D>(case, mode, false)
}

fn check_with_couples<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    check_symmetry::<D>(case, mode, true)
}

invariant!(symmetric_without_couples, check_without_couples, 8;
    plane_strain: D2 PlaneStrain,
    plane_stress: D2 PlaneStress);
invariant!(skew_is_net_couple, check_with_couples, 8;
    three_d: D3 ThreeD,
    plane_strain: D2 PlaneStrain);
