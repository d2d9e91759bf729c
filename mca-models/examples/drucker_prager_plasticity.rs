//! A user-defined material through the traits: non-dilatant Drucker-Prager plasticity.
//!
//! Yield on the von Mises intensity with a pressure-dependent limit (tension positive,
//! `p = tr(sigma) / 3`): `sigma_int <= sigma_y(eps_p) - 3 alpha p` (i.e. `k - alpha I1`).
//! Non-dilatant: the return scales only the deviator (`M`), so `p` stays fixed and (6.1)
//! becomes `s_tr - 3 G d = sigma_y(eps_p + d) - 3 alpha p`; any [`Hardening`] solves it
//! with the shifted trial `s_tr + 3 alpha p`. Run:
//! `cargo run -p mca-models --example drucker_prager_plasticity`.

use mca_core::material::IsotropicElastic;
use mca_core::math::{Dim, Real, Sym3, SymTensor, D3};
use mca_core::response::ResponseFunction;
use mca_models::plastic::{Hardening, PerfectlyPlastic, PlasticState};

/// Drucker-Prager with hardening `H`, one material; `alpha` dimensionless.
struct DruckerPrager<H> {
    elastic: IsotropicElastic,
    hardening: H,
    alpha: Real,
}

/// Floor of `M` beyond the tension apex (`sigma_y - 3 alpha p <= 0`): the solver's
/// pair corrector divides by `2 G M`, so `M` must stay > 0.
const M_MIN: Real = 1e-6;

impl<D: Dim, H: Hardening> ResponseFunction<D> for DruckerPrager<H> {
    type State = PlasticState;
    const HAS_CORRECTION: bool = true;

    fn materials(&self) -> usize {
        1
    }
    fn elastic(&self, _id: u16) -> &IsotropicElastic {
        &self.elastic
    }
    fn return_factor(&self, _id: u16, trial: &D::Sym, st: &mut PlasticState, _dt: Real) -> Real {
        let (s_tr, shift) = (trial.von_mises(), 3.0 * self.alpha * trial.mean());
        let h = &self.hardening;
        if s_tr + shift <= h.yield_stress(st.eps_p) {
            return 1.0; // elastic
        }
        let three_g = 3.0 * self.elastic.shear();
        let d = h.plastic_increment(st.eps_p, s_tr + shift, three_g);
        let s_new = h.yield_stress(st.eps_p + d) - shift;
        if s_new <= M_MIN * s_tr {
            st.eps_p += (1.0 - M_MIN) * s_tr / three_g; // apex: deviator removed
            return M_MIN;
        }
        st.eps_p += d;
        s_new / s_tr
    }
    fn plastic_strain(st: &PlasticState) -> Real {
        st.eps_p
    }
    fn yield_stress(&self, _id: u16, st: &PlasticState) -> Option<Real> {
        Some(self.hardening.yield_stress(st.eps_p))
    }
}

/// Strain-driven material point: elastic trial, then `sigma = p I + M (sigma^tr - p I)`.
/// Applies the mean stress `p` (Pa) elastically, then pure shear to `gamma = 1 %` in
/// 1000 steps; returns the final shear stress `tau_xy`, Pa.
fn shear_under_pressure<R: ResponseFunction<D3, State = PlasticState>>(model: &R, p: Real) -> Real {
    let el = *model.elastic(0);
    let (mut sigma, mut state) = (Sym3::zero(), PlasticState::default());
    let shear = Sym3::new(0.0, 0.0, 0.0, 0.5e-5, 0.0, 0.0);
    let volume = Sym3::isotropic(p / (3.0 * el.bulk()));
    for deps in std::iter::once(volume).chain(std::iter::repeat_n(shear, 1000)) {
        let trial = sigma + deps * (2.0 * el.shear()) + Sym3::isotropic(el.lambda() * deps.trace());
        let m = model.return_factor(0, &trial, &mut state, 0.0);
        let mean = Sym3::isotropic(trial.mean());
        sigma = mean + (trial - mean) * m;
    }
    assert!(
        (sigma.mean() - p).abs() <= 1e-9 * p.abs() + 1e-3,
        "p is kept"
    );
    sigma.c[3]
}

fn main() {
    let model = DruckerPrager {
        elastic: IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap(),
        hardening: PerfectlyPlastic::new(200e6).unwrap(),
        alpha: 0.1,
    };
    for p in [-100e6, 0.0, 100e6] {
        let tau = shear_under_pressure(&model, p);
        let expected = (200e6 - 3.0 * 0.1 * p) / 3f64.sqrt(); // 132.79, 115.47, 98.15 MPa
        println!("p = {:6.1} MPa: tau_y = {:.4} MPa", p / 1e6, tau / 1e6);
        assert!(
            (tau - expected).abs() < 1e-6 * expected,
            "expected {expected} Pa"
        );
    }
}
