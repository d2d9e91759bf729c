//! Shared set-ups of the workspace's integration tests.

use mca_core::material::StressMode;
use mca_core::math::{Dim, VectorSpace};
use mca_core::packing::Packing;
use mca_core::response::ResponseFunction;
use mca_core::solver::{Damping, Solver, SolverConfig};
use mca_core::switching::Never;

/// A solver at half the stable time-step estimate with Cundall local damping 0.3 and
/// the default mean-stress scheme (quasi-static loading).
pub fn damped_solver<D: Dim, R: ResponseFunction<D> + Clone>(
    packing: &Packing<D>,
    model: R,
    mode: StressMode,
) -> Solver<D, R, Never> {
    let probe = Solver::new(packing, model.clone(), Never, SolverConfig::new(mode, 1e-9)).unwrap();
    let mut config = SolverConfig::new(mode, 0.5 * probe.stable_time_step());
    config.damping = Damping {
        local: 0.3,
        viscous: 0.0,
    };
    Solver::new(packing, model, Never, config).unwrap()
}

/// The automata of the lowest and of the highest layer along y: `(bottom, top)`.
pub fn end_layers<D: Dim>(packing: &Packing<D>) -> (Vec<u32>, Vec<u32>) {
    let y = |i: usize| packing.positions[i].get(1);
    let (lo, hi) =
        (0..packing.len()).fold((f64::MAX, f64::MIN), |a, i| (a.0.min(y(i)), a.1.max(y(i))));
    let tol = 1e-6 * packing.spacing;
    let layer = |at: f64| -> Vec<u32> {
        (0..packing.len())
            .filter(|&i| (y(i) - at).abs() < tol)
            .map(|i| i as u32)
            .collect()
    };
    (layer(lo), layer(hi))
}
