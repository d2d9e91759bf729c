//! Nonlinear hardening curves in uniaxial tension (formulation 12.5 with the scene's
//! `ludwik` and `perfect` curves): where the stress is uniaxial, every point of the flow
//! branch lies on the curve, `sigma = sigma_y(eps_p)` with `eps_p = eps - sigma / E`.
//! The check is pointwise, so it needs no straight-line fit and holds for any curve.

use super::plastic::{Case, Curve, Mat};
use super::plastic_paths::argmax;
use super::{CaseResult, Figure};
use anyhow::{bail, Result};

/// The hardening curve of a verification material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Flow {
    /// `sigma_y0 + H eps_p` with the material's `slope` and `slope_kind`.
    Linear,
    /// Ludwik `sigma_y0 + k eps_p^n`: `k` in Pa, `n` dimensionless.
    Ludwik {
        /// Strength coefficient, Pa.
        k: f64,
        /// Exponent, 1.
        n: f64,
    },
    /// No hardening: `sigma_y = sigma_y0`.
    Perfect,
}

impl Flow {
    /// The scene's `hardening = { ... }` table for a non-linear curve; `None` for
    /// [`Flow::Linear`], whose table needs the material's slope.
    pub fn scene_table(&self) -> Option<String> {
        match *self {
            Flow::Linear => None,
            Flow::Ludwik { k, n } => Some(format!("{{ kind = \"ludwik\", k = {k:e}, n = {n} }}")),
            Flow::Perfect => Some("{ kind = \"perfect\" }".into()),
        }
    }
}

impl Mat {
    /// `sigma_y(eps_p)` of the material's curve, Pa.
    pub fn flow_stress(&self, eps_p: f64) -> f64 {
        let (sy0, eps_p) = (self.yield_stress, eps_p.max(0.0));
        match self.flow {
            Flow::Linear => sy0 + self.plastic_modulus() * eps_p,
            Flow::Ludwik { k, n } => sy0 + k * eps_p.powf(n),
            Flow::Perfect => sy0,
        }
    }

    /// The uniaxial stress at total strain `eps`, Pa: `E eps` below yield, else the
    /// root of `sigma = sigma_y(eps - sigma / E)` (bisection; the right side falls as
    /// `sigma` grows, so the root is unique).
    pub fn uniaxial_stress(&self, eps: f64) -> f64 {
        let (young, sy0) = (self.young, self.yield_stress);
        if young * eps <= sy0 {
            return young * eps;
        }
        let (mut lo, mut hi) = (sy0, young * eps);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid < self.flow_stress(eps - mid / young) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

impl Case {
    /// Uniaxial tension with a non-linear curve: the flow stress at the loading point
    /// farthest off `sigma_y(eps_p)` (from 1.5 times the yield strain to the peak),
    /// for the gauge's `sigma_yy` (checked in 2D plane stress, reported in 3D) and, in
    /// 3D, the core's von Mises stress `sigma_yy - (sigma_xx + sigma_zz) / 2`
    /// (`lateral`, checked); and the unloading modulus.
    pub(super) fn flow_results(
        &self,
        curve: &Curve,
        lateral: Option<&Curve>,
        automata: usize,
        wall: f64,
        figures: &mut Vec<Figure>,
    ) -> Result<Vec<CaseResult>> {
        let m = self.mat;
        let (e, sy0) = (m.young, m.yield_stress);
        let k_peak = argmax(curve, |p| p.0);
        let (eps_peak, sig_peak) = curve[k_peak];
        let flowing = |p: &&(f64, f64)| p.0 >= 1.5 * sy0 / e;
        // The point of the loading branch farthest off the curve: (measured, expected).
        let worst = |branch: &[(f64, f64)]| {
            branch
                .iter()
                .filter(flowing)
                .map(|&(eps, sig)| (sig, m.flow_stress(eps - sig / e)))
                .max_by(|a, b| (a.0 / a.1 - 1.0).abs().total_cmp(&(b.0 / b.1 - 1.0).abs()))
        };
        let load = &curve[..=k_peak];
        let unloading: Curve = curve[k_peak..]
            .iter()
            .copied()
            .filter(|p| p.1 < 0.9 * sig_peak && p.1 > 0.1 * sig_peak)
            .collect();
        let (Some((sig, expected)), true) = (worst(load), unloading.len() >= 3) else {
            bail!(
                "case {}: too few points on the flow or unloading branch",
                self.name
            );
        };
        let e_unload = super::plastic::fit(&unloading).0;
        let analytic = (0..=60)
            .map(|k| {
                let eps = eps_peak * k as f64 / 60.0;
                (eps, m.uniaxial_stress(eps))
            })
            .collect();
        figures.push(Figure {
            case: self.name.into(),
            x: "gauge strain eps_yy".into(),
            y: "core stress sigma_yy".into(),
            measured_label: format!("MCA, {} automata", self.lattice),
            measured: curve.clone(),
            analytic_label: "uniaxial stress on the hardening curve".into(),
            analytic,
        });
        // In 3D the compliant layer of the free faces leaves a lateral tension in the
        // core (FCC with Ludwik hardening, 12 automata across: 1.2 % of sigma_yy at 1.5
        // times the yield strain, 1.9 % at the peak), so its sigma_yy is not the
        // uniaxial stress of the curve (1.4 % and 2.1 % above it), while its von Mises
        // stress lies within 7e-4 of it: sigma_yy is reported, von Mises checked.
        let sigma_yy_tol = (self.dim == 2).then_some(0.02);
        let mut out = vec![
            self.result("flow_stress", expected, sig, sigma_yy_tol, automata, wall),
            self.result("unloading_modulus", e, e_unload, Some(0.02), automata, wall),
        ];
        if let Some((sig, expected)) = lateral.and_then(|lat| worst(&lat[..=k_peak])) {
            out.push(self.result(
                "von_mises_flow_stress",
                expected,
                sig,
                Some(0.02),
                automata,
                wall,
            ));
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::super::plastic::{LUDWIK, PERFECT};

    #[test]
    fn uniaxial_stress_lies_on_the_curve() {
        let (e, sy0) = (LUDWIK.young, LUDWIK.yield_stress);
        assert_eq!(LUDWIK.uniaxial_stress(1e-3), 70e6);
        let eps = 0.01;
        let s = LUDWIK.uniaxial_stress(eps);
        let on_curve = LUDWIK.flow_stress(eps - s / e);
        assert!((s / on_curve - 1.0).abs() < 1e-12, "{s} against {on_curve}");
        // eps_p = 0.01 - 265.47e6 / 70e9 = 6.207e-3; 200 + 500 * 6.207e-3^0.4 = 265.47 MPa.
        assert!((s - 265.47e6).abs() < 0.05e6, "{s}");
        assert!((PERFECT.uniaxial_stress(eps) / sy0 - 1.0).abs() < 1e-12);
    }
}
