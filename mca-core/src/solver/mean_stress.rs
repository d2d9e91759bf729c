//! The implicit pivot (mean-stress) coupling of a step (formulation 4).
//!
//! Unknowns are the pivot increments `dp_i`. With `a_ij = S_ij q0_ij / (d_p Omega_i)`
//! over the pairs that transmit force, `b_i = sum_j a_ij dr_ij / C_ij` and the series
//! weights `w`, the relation (4.2) is
//! `dp_i = b_i + c_i (sum_j a_ij w_i + z) dp_i + sum_j a_ij w_j c_j dp_j`,
//! where `z = 1/3` for the virtual `zz` face of plane strain (PE-3) and 0 otherwise.

use super::config::MeanStressScheme;
use super::Solver;
use crate::math::{Dim, Real};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Off-diagonal sum `sum_j a_ij w_j c_j dp_j` of automaton `a` for increments `dp`.
    #[inline]
    fn pivot_coupling(&self, a: usize, dp: &[Real]) -> Real {
        let au = &self.automata;
        let p = &self.pairs;
        let inv = 1.0 / (self.config.mode.pivot_dim() * au.volume[a]);
        let mut s = 0.0;
        for &e in self.incidence.of(a) {
            let k = (e >> 1) as usize;
            if !p.active[k] {
                continue;
            }
            let side = (e & 1) as usize;
            let other = p.ij[k][1 - side] as usize;
            let w_other = if side == 0 {
                1.0 - p.weight[k]
            } else {
                p.weight[k]
            };
            let c_other = self.consts[au.material[other] as usize].c;
            s += p.area[k] * p.q0[k][side] * inv * w_other * c_other * dp[other];
        }
        s
    }

    /// Step 5: solves for the pivot increments into `automata.dpivot`; returns the
    /// number of sweeps made.
    pub(super) fn solve_pivot(&mut self) -> u32 {
        let n = self.automata.len();
        let z = if self.config.mode.has_virtual_zz() {
            1.0 / 3.0
        } else {
            0.0
        };
        let explicit = matches!(self.config.mean_stress, MeanStressScheme::Explicit);
        {
            let au = &self.automata;
            let p = &self.pairs;
            let dpd = self.config.mode.pivot_dim();
            for a in 0..n {
                let ca = self.consts[au.material[a] as usize];
                let inv = 1.0 / (dpd * au.volume[a]);
                let mut b = 0.0;
                let mut dsum = 0.0;
                let mut theta = 0.0;
                for &e in self.incidence.of(a) {
                    let k = (e >> 1) as usize;
                    if !p.active[k] {
                        continue;
                    }
                    let side = (e & 1) as usize;
                    let s = p.area[k] * p.q0[k][side];
                    let w_self = if side == 0 {
                        p.weight[k]
                    } else {
                        1.0 - p.weight[k]
                    };
                    let dr_c = p.dr[k] / p.compliance[k];
                    b += s * inv * dr_c;
                    dsum += s * inv * w_self;
                    theta += s * dr_c / ca.two_g;
                }
                self.rhs[a] = b;
                self.diag[a] = ca.c * (dsum + z);
                if explicit {
                    self.dp_next[a] = ca.k_d * theta / au.volume[a];
                }
            }
        }
        if explicit {
            std::mem::swap(&mut self.automata.dpivot, &mut self.dp_next);
            return 0;
        }
        // Local predictor, exact for uniform increments: dp_j = dp_i in (4.2).
        {
            let au = &self.automata;
            let p = &self.pairs;
            let dpd = self.config.mode.pivot_dim();
            for a in 0..n {
                let inv = 1.0 / (dpd * au.volume[a]);
                let mut off = 0.0;
                for &e in self.incidence.of(a) {
                    let k = (e >> 1) as usize;
                    if !p.active[k] {
                        continue;
                    }
                    let side = (e & 1) as usize;
                    let other = p.ij[k][1 - side] as usize;
                    let w_other = if side == 0 {
                        1.0 - p.weight[k]
                    } else {
                        p.weight[k]
                    };
                    off += p.area[k]
                        * p.q0[k][side]
                        * inv
                        * w_other
                        * self.consts[au.material[other] as usize].c;
                }
                self.dp_next[a] = self.rhs[a] / (1.0 - self.diag[a] - off);
            }
        }
        std::mem::swap(&mut self.automata.dpivot, &mut self.dp_next);
        match self.config.mean_stress {
            MeanStressScheme::Explicit => 0,
            MeanStressScheme::PredictorCorrector => {
                // One plain Jacobi sweep (the seed's corrector).
                for a in 0..n {
                    let dp = &self.automata.dpivot;
                    self.dp_next[a] =
                        self.rhs[a] + self.diag[a] * dp[a] + self.pivot_coupling(a, dp);
                }
                std::mem::swap(&mut self.automata.dpivot, &mut self.dp_next);
                1
            }
            MeanStressScheme::Converged { tol, max_sweeps } => {
                let mut sweeps = 0;
                while sweeps < max_sweeps {
                    let mut change: Real = 0.0;
                    let mut scale: Real = 0.0;
                    for a in 0..n {
                        let dp = &self.automata.dpivot;
                        let next =
                            (self.rhs[a] + self.pivot_coupling(a, dp)) / (1.0 - self.diag[a]);
                        change = change.max((next - dp[a]).abs());
                        scale = scale.max(next.abs());
                        self.dp_next[a] = next;
                    }
                    std::mem::swap(&mut self.automata.dpivot, &mut self.dp_next);
                    sweeps += 1;
                    if change <= tol * scale || scale == 0.0 {
                        break;
                    }
                }
                sweeps
            }
        }
    }
}
