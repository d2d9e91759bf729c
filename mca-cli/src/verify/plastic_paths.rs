//! Elastic-plastic paths beyond uniaxial tension (formulation 12.5, 12.6): yield in
//! pure shear, and a tension-compression cycle whose reverse yield tells isotropic
//! hardening (reverse yield at minus the peak stress) from kinematic hardening (at the
//! peak stress minus twice the initial yield stress).

use super::plastic::{fit, Case, Curve, NU};
use super::{CaseResult, Figure};
use anyhow::{bail, Result};

impl Case {
    pub(super) fn dimension_name(&self) -> &'static str {
        match (self.dim, self.plane_stress) {
            (3, _) => "3d",
            (_, true) => "2d-plane-stress",
            _ => "2d-plane-strain",
        }
    }

    /// Whether the analytic uniaxial-stress values of formulation 12.5 apply (3D and
    /// plane stress; plane strain has no closed form after yield).
    pub(super) fn uniaxial_stress(&self) -> bool {
        self.dim == 3 || self.plane_stress
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn result(
        &self,
        quantity: &str,
        expected: f64,
        measured: f64,
        tol: Option<f64>,
        automata: usize,
        wall: f64,
    ) -> CaseResult {
        CaseResult::new(
            self.name,
            self.dimension_name(),
            self.lattice,
            quantity,
            expected,
            measured,
            tol,
            automata,
            wall,
        )
    }

    /// Pure shear: shear modulus, yield in shear `sigma_y / sqrt 3` (12.6, also in
    /// plane strain, where pure shear keeps `sigma_zz = 0`) and the tangent
    /// `G_t = G (H/3) / (G + H/3)`, from the gauge curve of engineering shear strain
    /// against shear stress.
    pub(super) fn shear_results(
        &self,
        curve: &Curve,
        automata: usize,
        wall: f64,
        figures: &mut Vec<Figure>,
    ) -> Result<Vec<CaseResult>> {
        let m = self.mat;
        let g = m.young / (2.0 * (1.0 + NU));
        let tau_y = m.yield_stress / 3f64.sqrt();
        let gamma_y = tau_y / g;
        let h3 = m.plastic_modulus() / 3.0;
        let g_t = g * h3 / (g + h3);
        let gamma_peak = curve.iter().map(|p| p.0).fold(f64::MIN, f64::max);
        let elastic: Curve = window(curve, 0.1 * gamma_y, 0.7 * gamma_y);
        let plastic: Curve = window(curve, 0.6 * gamma_peak, 0.95 * gamma_peak);
        if elastic.len() < 3 || plastic.len() < 3 || gamma_peak < 2.0 * gamma_y {
            bail!("case {}: too few points on the shear curve", self.name);
        }
        let (g1, b1) = fit(&elastic);
        let (g2, b2) = fit(&plastic);
        let tau_measured = g1 * (b2 - b1) / (g1 - g2) + b1;
        figures.push(Figure {
            case: self.name.into(),
            x: "gauge shear strain gamma".into(),
            y: "core shear stress tau".into(),
            measured_label: format!("MCA, {} automata", self.lattice),
            measured: curve.clone(),
            analytic_label: "analytic (formulation 12.6)".into(),
            analytic: vec![
                (0.0, 0.0),
                (gamma_y, tau_y),
                (gamma_peak, tau_y + g_t * (gamma_peak - gamma_y)),
            ],
        });
        Ok(vec![
            self.result("shear_modulus", g, g1, Some(0.02), automata, wall),
            self.result(
                "shear_yield_stress",
                tau_y,
                tau_measured,
                Some(0.03),
                automata,
                wall,
            ),
            self.result("shear_tangent_modulus", g_t, g2, Some(0.05), automata, wall),
        ])
    }

    /// Tension to the peak strain, then compression to minus the peak strain: the
    /// reverse yield stress (isotropic hardening: minus the peak stress) and the
    /// compressive tangent modulus, also of the core's von Mises stress when its
    /// `lateral` curve (`sigma_yy - (sigma_xx + sigma_zz) / 2`, 3D) is given.
    pub(super) fn cycle_results(
        &self,
        curve: &Curve,
        lateral: Option<&Curve>,
        automata: usize,
        wall: f64,
        figures: &mut Vec<Figure>,
    ) -> Result<Vec<CaseResult>> {
        let m = self.mat;
        let uniaxial = self.uniaxial_stress();
        // Plane strain has no closed form after yield; its loop is reported only.
        let (e, et) = if uniaxial {
            (m.young, m.tangent_modulus())
        } else {
            (m.young / (1.0 - NU * NU), f64::NAN)
        };
        let k_peak = argmax(curve, |p| p.0);
        let (eps_peak, sig_peak) = curve[k_peak];
        let back = &curve[k_peak..];
        let k_min = argmax(back, |p| -p.0);
        let reverse = &back[..=k_min];
        let eps_min = reverse[k_min].0;
        // The analytic stress at the gauge's own peak strain (the gauge stretches a
        // little more than the nominal peak); plane strain: the measured peak.
        let sigma_peak = if uniaxial {
            m.yield_stress + et * (eps_peak - m.yield_stress / e)
        } else {
            sig_peak
        };
        // Analytic reversal strain and the windows: the elastic unloading line within
        // +-0.8 of the peak stress, the compressive flow in the far half.
        let eps_rev = eps_peak - 2.0 * sigma_peak / e;
        let elastic: Curve = reverse
            .iter()
            .copied()
            .filter(|p| p.1 < 0.8 * sig_peak && p.1 > -0.8 * sig_peak)
            .collect();
        let span = eps_rev - eps_min;
        let flow = window(reverse, eps_min + 0.05 * span, eps_min + 0.5 * span);
        if elastic.len() < 3 || flow.len() < 3 || span <= 0.0 {
            bail!("case {}: too few points on the reversed branch", self.name);
        }
        let (e1, b1) = fit(&elastic);
        let (e2, b2) = fit(&flow);
        // The same window of the von Mises stress's curve (same rows as `curve`).
        let vm_slope = lateral.map(|lat| {
            let reverse = &lat[k_peak..][..=k_min];
            fit(&window(
                reverse,
                eps_min + 0.05 * span,
                eps_min + 0.5 * span,
            ))
            .0
        });
        let reverse_yield = e1 * (b2 - b1) / (e1 - e2) + b1;
        let mut analytic = vec![(0.0, 0.0)];
        if uniaxial {
            let eps_y = m.yield_stress / e;
            analytic.extend([
                (eps_y, m.yield_stress),
                (eps_peak, sigma_peak),
                (eps_rev, -sigma_peak),
                (eps_min, -sigma_peak - et * (eps_rev - eps_min)),
            ]);
        } else {
            let eps_y = m.yield_stress / (1.0 - NU + NU * NU).sqrt() / e;
            analytic.push((eps_y, e * eps_y));
        }
        figures.push(Figure {
            case: self.name.into(),
            x: "gauge strain eps_yy".into(),
            y: "core stress sigma_yy".into(),
            measured_label: format!("MCA, {} automata", self.lattice),
            measured: curve.clone(),
            analytic_label: "isotropic hardening (formulation 12.5)".into(),
            analytic,
        });
        let mut out = vec![self.result(
            "reverse_yield_stress",
            -sigma_peak,
            reverse_yield,
            uniaxial.then_some(0.03),
            automata,
            wall,
        )];
        if uniaxial {
            out.push(self.result(
                "reverse_tangent_modulus",
                et,
                e2,
                Some(0.05),
                automata,
                wall,
            ));
            if let Some(slope) = vm_slope {
                out.push(self.result(
                    "von_mises_reverse_tangent_modulus",
                    et,
                    slope,
                    Some(0.05),
                    automata,
                    wall,
                ));
            }
        }
        Ok(out)
    }
}

/// Points with strain in `[lo, hi]`.
fn window(curve: &[(f64, f64)], lo: f64, hi: f64) -> Curve {
    curve
        .iter()
        .copied()
        .filter(|p| p.0 >= lo && p.0 <= hi)
        .collect()
}

/// Index of the largest `key`.
pub(super) fn argmax(curve: &[(f64, f64)], key: impl Fn(&(f64, f64)) -> f64) -> usize {
    curve
        .iter()
        .enumerate()
        .max_by(|a, b| key(a.1).total_cmp(&key(b.1)))
        .map_or(0, |x| x.0)
}
