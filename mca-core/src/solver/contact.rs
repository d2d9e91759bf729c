//! Unlinked contacts (formulation 9.1): unilateral in the normal direction (compression
//! only, with gap memory), Coulomb friction with static and kinetic coefficients in
//! shear, no couples.

use super::state::pair_state;
use super::Solver;
use crate::error::{Error, Result};
use crate::math::{Dim, Real, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use serde::{Deserialize, Serialize};

/// Coulomb friction of unlinked contacts (dimensionless coefficients).
///
/// A sticking contact slips once its trial shear `|tau|` exceeds `mu_s |sigma|`; a
/// slipping contact is held at `mu_k |sigma|` and sticks again in the first step whose
/// trial shear is below that.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// Static coefficient `mu_s >= 0`.
    pub static_coefficient: Real,
    /// Kinetic coefficient `0 <= mu_k <= mu_s`.
    pub kinetic_coefficient: Real,
}

impl Default for Friction {
    /// `mu_s = mu_k = 0.5`.
    fn default() -> Self {
        Friction {
            static_coefficient: 0.5,
            kinetic_coefficient: 0.5,
        }
    }
}

impl Friction {
    /// Friction with static coefficient `mu_s` and kinetic coefficient `mu_k`.
    pub fn new(mu_s: Real, mu_k: Real) -> Result<Self> {
        let f = Friction {
            static_coefficient: mu_s,
            kinetic_coefficient: mu_k,
        };
        f.validate()?;
        Ok(f)
    }

    /// Checks `0 <= mu_k <= mu_s`, both finite.
    pub fn validate(&self) -> Result<()> {
        let (s, k) = (self.static_coefficient, self.kinetic_coefficient);
        if !(s.is_finite() && k.is_finite() && s >= 0.0 && k >= 0.0) {
            return Err(Error::Invalid {
                what: "friction".into(),
                why: format!("coefficients must be finite and >= 0 (static {s}, kinetic {k})"),
            });
        }
        if k > s {
            return Err(Error::Invalid {
                what: "friction".into(),
                why: format!("the kinetic coefficient {k} exceeds the static one {s}"),
            });
        }
        Ok(())
    }
}

/// Caps a trial shear `t_tr` of a closed contact with normal stress `sigma <= 0`.
/// Returns the new shear and whether the contact slips.
#[inline]
pub(super) fn friction_cap<V: VectorSpace>(
    t_tr: V,
    sigma: Real,
    sliding: bool,
    f: &Friction,
) -> (V, bool) {
    let mag = t_tr.norm();
    let stick = if sliding {
        f.kinetic_coefficient
    } else {
        f.static_coefficient
    };
    if mag <= stick * (-sigma) {
        return (t_tr, false);
    }
    let cap = f.kinetic_coefficient * (-sigma);
    (t_tr * (cap / mag), true)
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Step 7 (contacts): clips the trial forces of closed unlinked pairs. A trial in
    /// tension opens the contact (gap: the part of the step's `dr` past zero force); a compressed contact keeps
    /// its normal force and has its shear capped by friction; couples are zero. The
    /// pair work is corrected to the clipped forces (mid-point rule) and the work of
    /// the slip is moved from the pair work to the friction account.
    pub(super) fn contact_law(&mut self) {
        let fr = self.config.friction;
        let au = &self.automata;
        let p = &mut self.pairs;
        let mut work = 0.0;
        let mut friction = 0.0;
        for k in 0..p.ij.len() {
            if p.state[k] == pair_state::LINKED || !p.active[k] {
                continue;
            }
            let pc = *p.constants(k);
            let (area, c, dr) = (pc.area, pc.compliance, p.dr[k]);
            let (s_tr, t_tr, m_tr) = (p.sigma[k], p.tau[k], p.couple[k]);
            let dl = p.dl[k];
            work -= 0.5 * m_tr.dot(&p.dphi[k]);
            p.couple[k] = D::AngVector::zero();
            if s_tr > 0.0 {
                // Opens: no force while the gap stays positive. The gap is the part of
                // this step's dr past the zero-force point of the (linear) step, so the
                // contact closes again at the distance where it opened.
                let [i, j] = p.ij[k];
                let (i, j) = (i as usize, j as usize);
                let ci = &self.consts[au.material[i] as usize];
                let cj = &self.consts[au.material[j] as usize];
                let w = pc.weight;
                let ds = dr / c + w * ci.c * au.dpivot[i] + (1.0 - w) * cj.c * au.dpivot[j];
                let g = if dr > 0.0 && ds >= s_tr {
                    dr * s_tr / ds
                } else {
                    s_tr * c
                };
                work -= area * 0.5 * (s_tr * dr + t_tr.dot(&dl));
                p.gap[k] = g.max(0.0);
                p.sigma[k] = 0.0;
                p.tau[k] = D::Vector::zero();
                p.active[k] = false;
                p.closed_steps[k] = 0;
                p.state[k] = pair_state::UNLINKED;
                continue;
            }
            let sliding = p.state[k] == pair_state::SLIDING;
            let (t_new, slips) = friction_cap(t_tr, s_tr, sliding, &fr);
            if slips {
                // Mid-point work of this step minus the change of the tangential
                // elastic energy S C |tau|^2 / 2: S C (t_tr - t_new) . (t_old + t_new) / 2.
                let t_old = t_tr - dl * (1.0 / c);
                friction += area * c * 0.5 * (t_tr - t_new).dot(&(t_old + t_new));
                work += area * 0.5 * (t_new - t_tr).dot(&dl);
                p.tau[k] = t_new;
                p.state[k] = pair_state::SLIDING;
            } else {
                p.state[k] = pair_state::UNLINKED;
            }
            p.closed_steps[k] = if s_tr < 0.0 {
                p.closed_steps[k].saturating_add(1)
            } else {
                0
            };
        }
        self.energy.pair_work += work - friction;
        self.energy.friction += friction;
    }
}
