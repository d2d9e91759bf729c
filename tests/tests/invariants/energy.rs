//! Formulation 11, item 3: energy of an undamped elastic run.
//!
//! `energy_balance()` is the kinetic energy plus the pair work accumulated by the
//! mid-point (trapezoidal) rule, which is exact for the linear pair laws, so it is the
//! elastic energy of the pairs up to the geometric nonlinearity. The linear elastic MCA
//! is conservative (formulation 10.2), and velocity Verlet conserves a modified energy
//! `H + O(dt^2)`: the balance oscillates with an amplitude of order `(omega dt)^2`,
//! does not drift, and the oscillation shrinks as `dt^2`.

use crate::support::*;
use mca_core::material::StressMode;
use mca_core::math::{Real, VectorSpace};
use mca_core::response::ResponseFunction;
use mca_core::solver::{MeanStressScheme, Solver};
use mca_core::switching::SwitchingCriterion;

/// Steps of the bounded-energy run.
const STEPS: u64 = 400;

/// Bound on `max_t |E(t) - E(0)| / K(0)` for a rough random state.
///
/// Verlet's energy error in a mode of frequency `omega` oscillates with a relative
/// amplitude of about `(omega dt)^2 / 8`; at `dt = 0.3 r0 / c_P` the highest modes have
/// `omega dt <= 2 * 0.3 / 0.654 = 0.92` (formulation 10.2), i.e. about 0.1 if all the
/// energy sat in them. Random velocities and spins put a fraction of it there:
/// measured up to 6e-3. A force law that does not match the work account (e.g. a
/// wrong sign or factor in one term) breaks this at order 1.
const MAX_DEVIATION: Real = 2e-2;

/// Bound on the drift, the change of the mean of `E` from the first to the last quarter
/// of the run, relative to `K(0)`: a conservative scheme does not drift; the bound
/// leaves room for the pivot solve's tolerance (1e-6) and the slow exchange of
/// energy between modes in the averages (measured up to 8e-5).
const MAX_DRIFT: Real = 1e-3;

fn check_energy_bounded<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    let scene = Scene::<D>::new(case, mode);
    let mut s = scene.elastic(scene.config());
    let mut rng = Rng::new(case.seed);
    Motion::typical(&scene, STEPS).apply(&mut s, &mut rng);
    let e0 = s.energy_balance();
    let k0 = s.kinetic_energy();
    prop_assert!(e0 == k0, "unstressed start: E0 = {e0:e}, K0 = {k0:e}");
    let mut hist = Vec::with_capacity(STEPS as usize);
    let mut worst: Real = 0.0;
    for n in 1..=STEPS {
        advance(&mut s)?;
        let e = s.energy_balance();
        hist.push(e);
        let dev = (e - e0).abs() / k0;
        worst = worst.max(dev);
        prop_assert!(
            dev <= MAX_DEVIATION,
            "step {}: |E - E0| / K0 = {:e} (kinetic {:e}, pair work {:e}, K0 {:e})",
            n,
            dev,
            s.kinetic_energy(),
            s.energy.pair_work,
            k0
        );
    }
    let q = hist.len() / 4;
    let first: Real = hist[..q].iter().sum::<Real>() / q as Real;
    let last: Real = hist[hist.len() - q..].iter().sum::<Real>() / q as Real;
    let drift = (last - first).abs() / k0;
    report("energy max deviation", worst);
    report("energy drift", drift);
    prop_assert!(
        drift <= MAX_DRIFT,
        "energy drift {drift:e} of K0 over {STEPS} steps"
    );
    Ok(())
}

invariant!(energy_bounded, check_energy_bounded, 16);

/// Smooth initial state of speed `amp`: one long-wavelength mode
/// `v = a sin(k . (x - c) + phi)` (quarter wavelength across the specimen) with the
/// continuum spin `omega = curl v / 2 = (k x a) cos(k . (x - c) + phi) / 2`, so that
/// little energy goes into the high-frequency modes and Verlet's error is in its
/// asymptotic `dt^2` regime.
fn smooth_state<D: Setup, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    s: &mut Solver<D, R, S>,
    rng: &mut Rng,
    amp: Real,
) {
    let n = s.automata.owned;
    let c = centroid::<D>(&s.automata.pos[..n]);
    let extent = s.automata.pos[..n]
        .iter()
        .map(|x| (*x - c).norm())
        .fold(0.0, Real::max);
    let mut dir = rng.vector::<D>();
    dir = dir * (1.0 / dir.norm());
    let k = dir * (std::f64::consts::PI / (2.0 * extent));
    let mut a = rng.vector::<D>();
    a = a * (amp / a.norm());
    let phi = std::f64::consts::PI * rng.uniform();
    for i in 0..n {
        let arg = k.dot(&(s.automata.pos[i] - c)) + phi;
        s.automata.vel[i] = a * arg.sin();
        s.automata.angvel[i] = D::cross(&k, &a) * (0.5 * arg.cos());
    }
}

/// Physical duration of the convergence runs, in steps of the default `dt`.
const ORDER_STEPS: u64 = 200;

/// `max_t |E(t) - E(0)| / E(0)` over `ORDER_STEPS` default steps, run with `dt / refine`.
fn energy_error<D: Setup>(scene: &Scene<D>, seed: u64, refine: u64) -> Result<Real, TestCaseError> {
    let mut cfg = scene.config();
    cfg.dt = scene.dt / refine as Real;
    // Converged far below the energy error, so that only the integrator's error is seen.
    cfg.mean_stress = MeanStressScheme::Converged {
        tol: 1e-9,
        max_sweeps: 1000,
    };
    let mut s = scene.elastic(cfg);
    smooth_state(&mut s, &mut Rng::new(seed), 1e-3 * scene.cp);
    let e0 = s.energy_balance();
    let mut worst: Real = 0.0;
    for _ in 0..ORDER_STEPS * refine {
        advance(&mut s)?;
        worst = worst.max((s.energy_balance() - e0).abs());
    }
    Ok(worst / e0)
}

/// Accepted range of `err(dt) / err(dt / 2)`: 4 for a second-order error; the next term
/// is of relative order `(omega dt)^2`, small for the smooth state (measured 3.99-4.09,
/// and 3.98-4.05 between `dt / 2` and `dt / 4`). A first-order error (e.g. positions
/// drifted with the old velocities, or forces of the old positions in the second half
/// kick) gives 2; an error that does not shrink (inconsistent work account) gives 1.
const ORDER_RANGE: (Real, Real) = (3.6, 4.4);

fn check_energy_order<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    let scene = Scene::<D>::new(case, mode);
    let e1 = energy_error(&scene, case.seed, 1)?;
    let e2 = energy_error(&scene, case.seed, 2)?;
    let ratio = e1 / e2;
    report("energy error ratio dt / (dt/2)", ratio);
    prop_assert!(
        ratio >= ORDER_RANGE.0 && ratio <= ORDER_RANGE.1,
        "energy error {:e} at dt, {:e} at dt/2: ratio {} ({} automata, N = {})",
        e1,
        e2,
        ratio,
        scene.packing.len(),
        D::N
    );
    prop_assert!(e1 <= MAX_DEVIATION, "energy error {e1:e} at dt");
    Ok(())
}

invariant!(energy_order, check_energy_order, 12);
