//! The estimates `mca check` prints: the memory of the solver and packing, and the wall
//! time of the run from a short burst of steps.

use crate::build::Built;
use anyhow::Result;
use mca_core::math::Dim;
use mca_core::response::ResponseFunction;
use mca_core::solver::Solver;
use mca_core::switching::SwitchingCriterion;
use serde::Serialize;
use std::mem::size_of_val;
use std::time::Instant;

/// Steps of the timing burst.
pub const BURST: u64 = 20;

/// Memory and run-time estimates of a scene.
#[derive(Clone, Debug, Serialize)]
pub struct Estimate {
    /// Solver state, incidence, scratch and packing, bytes.
    pub memory_bytes: u64,
    /// Steps timed.
    pub burst_steps: u64,
    /// Wall time per step in the burst, s.
    pub step_wall_s: f64,
    /// Automaton-steps per second in the burst.
    pub automaton_steps_per_s: f64,
    /// Estimated wall time of the whole run, s.
    pub run_wall_s: f64,
}

/// Measures a built scene's solver: its memory, then `burst` steps (which advance it).
pub fn measure<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    built: &Built<D>,
    solver: &mut Solver<D, R, S>,
    burst: u64,
) -> Result<Estimate> {
    let n = solver.automata.len();
    let snapshot = solver.export_snapshot(|_, out| {
        out.extend(std::iter::repeat_n(0.0, size_of::<R::State>().div_ceil(8)))
    });
    let incidence = size_of_val(solver.incidence.offsets.as_slice())
        + size_of_val(solver.incidence.entries.as_slice());
    // Pivot scratch (3 floats), boundary masks and external forces per automaton.
    let scratch = n * (3 * 8 + 6 + 1) + size_of_val(solver.automata.pos.as_slice());
    let p = &built.packing;
    let packing = size_of_val(p.positions.as_slice())
        + size_of_val(p.volumes.as_slice())
        + size_of_val(p.materials.as_slice())
        + size_of_val(p.pairs.as_slice());
    let memory_bytes = (snapshot.bytes() + incidence + scratch + packing) as u64;
    let steps = burst.min(built.steps).max(1);
    let start = Instant::now();
    solver.run(steps)?;
    let step_wall_s = start.elapsed().as_secs_f64() / steps as f64;
    Ok(Estimate {
        memory_bytes,
        burst_steps: steps,
        step_wall_s,
        automaton_steps_per_s: solver.automata.owned as f64 / step_wall_s.max(1e-12),
        run_wall_s: step_wall_s * built.steps as f64,
    })
}

/// `1.23 GiB`, `45.6 MiB`, `789 KiB`.
pub fn bytes(b: u64) -> String {
    let b = b as f64;
    if b >= 2f64.powi(30) {
        format!("{:.2} GiB", b / 2f64.powi(30))
    } else if b >= 2f64.powi(20) {
        format!("{:.1} MiB", b / 2f64.powi(20))
    } else {
        format!("{:.0} KiB", (b / 1024.0).ceil())
    }
}

/// `3 h 12 min`, `4 min 05 s`, `12.3 s`.
pub fn duration(s: f64) -> String {
    if s >= 3600.0 {
        format!(
            "{} h {:02} min",
            (s / 3600.0) as u64,
            ((s % 3600.0) / 60.0) as u64
        )
    } else if s >= 60.0 {
        format!("{} min {:02} s", (s / 60.0) as u64, (s % 60.0) as u64)
    } else {
        format!("{s:.1} s")
    }
}
