//! Where the time of a step goes.

use std::time::Instant;

/// Accumulated wall time per phase of a step, s.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timers {
    /// Search for new contacts (the displacement check and the list builds).
    pub contacts: f64,
    /// Pair kinematics and frame rotation.
    pub kinematics: f64,
    /// Pivot (mean-stress) solve.
    pub mean_stress: f64,
    /// Pair force update.
    pub pair_update: f64,
    /// Plastic correction.
    pub plastic: f64,
    /// Switching and contacts.
    pub switching: f64,
    /// Force, torque and stress sums of the step (scattered from the pairs; the name
    /// is kept for the readers of the phase table).
    pub gather: f64,
    /// Integration, damping and boundary conditions.
    pub integrate: f64,
    /// Total pivot sweeps.
    pub sweeps: u64,
    /// Total plastic corrector passes (re-split, gather, return).
    pub plastic_passes: u64,
    /// Steps in which some automaton yielded (and the corrector ran).
    pub plastic_steps: u64,
    /// Most plastic corrector passes of one step.
    pub max_plastic_passes: u32,
    /// Steps whose plastic return stopped at `plastic.max_passes` (above 1) with a
    /// residual above `plastic.tol`.
    pub plastic_unconverged: u64,
    /// Largest residual at such a stop (relative).
    pub plastic_worst_residual: f64,
    /// Steps counted.
    pub steps: u64,
}

impl Timers {
    /// Sum of all phases, s.
    pub fn total(&self) -> f64 {
        self.contacts
            + self.kinematics
            + self.mean_stress
            + self.pair_update
            + self.plastic
            + self.switching
            + self.gather
            + self.integrate
    }
    /// Rows `(phase, seconds)` for reports.
    pub fn rows(&self) -> [(&'static str, f64); 8] {
        [
            ("contact search", self.contacts),
            ("pair kinematics", self.kinematics),
            ("mean-stress sweeps", self.mean_stress),
            ("pair update", self.pair_update),
            ("plastic correction", self.plastic),
            ("switching", self.switching),
            ("force gather", self.gather),
            ("integration", self.integrate),
        ]
    }
}

/// Adds the time since `*t` to `acc` and restarts `*t`.
#[inline]
pub(crate) fn lap(t: &mut Instant, acc: &mut f64) {
    let now = Instant::now();
    *acc += (now - *t).as_secs_f64();
    *t = now;
}
