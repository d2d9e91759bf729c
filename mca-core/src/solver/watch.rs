//! Blow-up detection (issue 8): every `check_every` steps the solver checks for
//! non-finite values, energy growth beyond a bound and excessive overlap, and stops
//! with an error that names the step, the automaton and the likely cause.
//!
//! * **Non-finite values**: the first automaton with a NaN or infinite position,
//!   velocity, spin, stress or force.
//! * **Energy growth**: `K + |W|` (kinetic energy plus pair work, J) may not exceed
//!   `energy_growth` times the energy available to the run, `K_0 + |W_0| + |W_ext -
//!   W_ext,0|` (the state when the watch started plus the work of the prescribed
//!   velocities and forces since). A correct run never exceeds it by more than the
//!   integrator's energy error (about 60 % at the critical step, a few percent at the
//!   default step); an explicit step above the stability limit grows exponentially and
//!   crosses any bound within a few hundred steps. The automaton named is the one with
//!   the largest kinetic energy.
//! * **Overlap**: a pair whose distance fell below `(1 - max_overlap) r0`.
//!
//! The checks cost one pass over the automata and one over the pairs.

use super::Solver;
use crate::error::{Error, Result};
use crate::math::Dim;
use crate::math::{Real, SymTensor, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;

/// Limits of the blow-up watch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WatchLimits {
    /// Largest admissible ratio of `K + |W|` to the energy available to the run
    /// (0: no energy check).
    pub energy_growth: Real,
    /// Largest admissible compression `(r0 - r) / r0` of a pair (0: no overlap check).
    pub max_overlap: Real,
}

impl Default for WatchLimits {
    fn default() -> Self {
        WatchLimits {
            energy_growth: 10.0,
            max_overlap: 0.5,
        }
    }
}

/// Reference of the energy check, J.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WatchReference {
    /// `K + |W|` when the watch started, J.
    pub energy: Real,
    /// External work when the watch started, J.
    pub external: Real,
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Records the energy reference of the watch if it has none (at the first step,
    /// and after a restore).
    pub(super) fn watch_start(&mut self) {
        if self.watch_reference.is_none() {
            self.watch_reference = Some(WatchReference {
                energy: self.kinetic_energy() + self.energy.pair_work.abs(),
                external: self.energy.external,
            });
        }
    }

    /// Forgets the energy reference: the next step takes the current state as the
    /// reference (after changing velocities or loads by hand).
    pub fn reset_watch(&mut self) {
        self.watch_reference = None;
    }

    /// What most likely went wrong, for the error messages.
    fn likely_cause(&self) -> String {
        let est = self.step_estimate();
        if self.config.dt > est.dt {
            format!(
                "the time step {:.3e} s is above the stable estimate {:.3e} s (set by \
                 automaton {}, {:.0} % rotational); lower it or use \"auto\"",
                self.config.dt,
                est.dt,
                est.automaton,
                100.0 * est.rotational_share
            )
        } else {
            format!(
                "the time step {:.3e} s is within the stable estimate {:.3e} s; check loads, \
                 prescribed velocities, contacts and materials for extreme values",
                self.config.dt, est.dt
            )
        }
    }

    /// Runs all checks of the watch (see the module documentation).
    pub fn check_watch(&self) -> Result<()> {
        self.check_finite()?;
        let lim = self.config.watch;
        let a = &self.automata;
        if lim.energy_growth > 0.0 {
            if let Some(reference) = self.watch_reference {
                let now = self.kinetic_energy() + self.energy.pair_work.abs();
                let available =
                    reference.energy + (self.energy.external - reference.external).abs();
                if now > lim.energy_growth * available && now > Real::MIN_POSITIVE {
                    let (worst, _) = (0..a.owned)
                        .map(|i| {
                            let e = a.mass[i] * a.vel[i].norm_squared()
                                + a.inertia[i] * a.angvel[i].norm_squared();
                            (i, e)
                        })
                        .fold((0, -1.0), |b, c| if c.1 > b.1 { c } else { b });
                    return Err(Error::Unstable {
                        step: self.step,
                        automaton: worst,
                        why: format!(
                            "kinetic energy plus pair work {now:.3e} J exceeds {} times the \
                             energy available to the run ({available:.3e} J); the automaton \
                             moving fastest is named",
                            lim.energy_growth
                        ),
                        hint: self.likely_cause(),
                    });
                }
            }
        }
        if lim.max_overlap > 0.0 {
            let p = &self.pairs;
            for k in 0..p.len() {
                if !p.active[k] {
                    continue;
                }
                let r0 = p.reference_distance(k, &self.automata.ref_pos);
                let strain = (p.dist[k] - r0) / r0;
                if strain < -lim.max_overlap {
                    let [i, j] = p.ij[k];
                    return Err(Error::Unstable {
                        step: self.step,
                        automaton: i as usize,
                        why: format!(
                            "automata {i} and {j} overlap: their distance is {:.1} % of the \
                             reference {:.3e} m (limit {:.0} % compression)",
                            100.0 * p.dist[k] / r0,
                            r0,
                            100.0 * lim.max_overlap
                        ),
                        hint: self.likely_cause(),
                    });
                }
            }
        }
        Ok(())
    }

    /// Returns an error naming the first automaton with a non-finite position,
    /// velocity, spin, stress or force.
    pub fn check_finite(&self) -> Result<()> {
        let a = &self.automata;
        for i in 0..a.owned {
            let quantity = if !a.pos[i].is_finite() {
                "position"
            } else if !a.vel[i].is_finite() {
                "velocity"
            } else if !a.angvel[i].is_finite() {
                "angular velocity"
            } else if self.stress_current && !a.stress[i].is_finite() {
                "stress"
            } else if !a.force[i].is_finite() {
                "force"
            } else {
                continue;
            };
            return Err(Error::NonFinite {
                step: self.step,
                automaton: i,
                quantity,
                hint: self.likely_cause(),
            });
        }
        Ok(())
    }
}
