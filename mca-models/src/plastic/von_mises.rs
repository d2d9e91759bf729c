//! [`VonMisesWilkins`]: von Mises plasticity with isotropic hardening by Wilkins' radial
//! return on the automaton's average stress (formulation 6.1-6.4).
//!
//! Per automaton and step, from the trial average stress `sigma^tr` (3D tensor, with `zz`
//! in plane strain):
//!
//! * `s_tr = sigma_int^tr = sqrt(3 J2(sigma^tr))`, `f = s_tr - sigma_y(eps_p_n)`;
//! * `f <= 0`: elastic, `M = 1`;
//! * otherwise solve `s_tr - 3 G d = sigma_y(eps_p_n + d)` for `d = Delta eps_p >= 0` (6.1),
//!   set `eps_p_{n+1} = eps_p_n + d` and return `M = sigma_y(eps_p_{n+1}) / s_tr in (0, 1]`.
//!
//! The solver then maps `sigma -> p_3 I + M (sigma - p_3 I)` through the specific forces
//! (6.2) and re-solves each pair with the secant stiffnesses `2 G M` (6.3). The mean
//! stress is untouched (plastic incompressibility), so a hydrostatic trial never yields.

use super::hardening::{AnyHardening, Hardening};
use super::plane_stress::plane_stress_return;
use mca_core::error::{Error, Result};
use mca_core::material::IsotropicElastic;
use mca_core::math::{Dim, Real, SymTensor};
use mca_core::response::ResponseFunction;
use serde::{Deserialize, Serialize};

/// Internal state of a plastic automaton.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlasticState {
    /// Equivalent plastic strain `eps_p = sum Delta eps_p` (dimensionless, `>= 0`).
    pub eps_p: Real,
}

/// One material of a [`VonMisesWilkins`] table: elastic constants and a hardening curve.
#[derive(Clone, Debug, PartialEq)]
pub struct PlasticMaterial<H> {
    /// Elastic constants (`E`, `nu`, `rho`).
    pub elastic: IsotropicElastic,
    /// Hardening curve `sigma_y(eps_p)`, Pa.
    pub hardening: H,
}

impl<H> PlasticMaterial<H> {
    /// From elastic constants and a hardening curve.
    pub fn new(elastic: IsotropicElastic, hardening: H) -> Self {
        PlasticMaterial { elastic, hardening }
    }
}

/// Von Mises plasticity, isotropic hardening `H`, Wilkins radial return, for a table of
/// materials. `VonMisesWilkins` alone means `VonMisesWilkins<AnyHardening>`, which serves
/// any mixture of the built-in curves.
#[derive(Clone, Debug)]
pub struct VonMisesWilkins<H: Hardening = AnyHardening> {
    materials: Vec<PlasticMaterial<H>>,
    /// `3 G` of each material, Pa.
    three_g: Vec<Real>,
}

impl<H: Hardening> VonMisesWilkins<H> {
    /// From a non-empty table; checks each material's elastic constants and that its curve
    /// has a finite initial yield stress `> 0` and a non-negative initial slope.
    pub fn new(materials: Vec<PlasticMaterial<H>>) -> Result<Self> {
        if materials.is_empty() {
            return Err(Error::Invalid {
                what: "materials".into(),
                why: "at least one material is needed".into(),
            });
        }
        if materials.len() > u16::MAX as usize + 1 {
            return Err(Error::Invalid {
                what: "materials".into(),
                why: format!(
                    "{} materials; at most 65536 are addressable",
                    materials.len()
                ),
            });
        }
        for (k, m) in materials.iter().enumerate() {
            m.elastic.validate()?;
            let (sy0, h0) = (m.hardening.initial(), m.hardening.slope(0.0));
            if !(sy0.is_finite() && sy0 > 0.0 && h0 >= 0.0) {
                return Err(Error::Invalid {
                    what: format!("hardening of material {k}"),
                    why: format!(
                        "sigma_y0 = {sy0} Pa, H(0) = {h0} Pa; need a finite sigma_y0 > 0 \
                         and H >= 0"
                    ),
                });
            }
        }
        let three_g = materials.iter().map(|m| 3.0 * m.elastic.shear()).collect();
        Ok(VonMisesWilkins { materials, three_g })
    }

    /// One material (id 0).
    pub fn single(elastic: IsotropicElastic, hardening: H) -> Result<Self> {
        Self::new(vec![PlasticMaterial::new(elastic, hardening)])
    }

    /// Material `id`.
    pub fn material(&self, id: u16) -> &PlasticMaterial<H> {
        &self.materials[id as usize]
    }

    /// The radial return on the von Mises intensity: for a trial intensity `s_trial` (Pa)
    /// returns `M = sigma_y(eps_p_{n+1}) / s_trial` (1 if `s_trial <= sigma_y(eps_p_n)`,
    /// or not a number) and advances `state.eps_p` by the solution `d` of (6.1).
    #[inline]
    pub fn radial_return(&self, id: u16, s_trial: Real, state: &mut PlasticState) -> Real {
        let h = &self.materials[id as usize].hardening;
        let f = s_trial - h.yield_stress(state.eps_p);
        if f.is_nan() || f <= 0.0 {
            return 1.0;
        }
        let d = h.plastic_increment(state.eps_p, s_trial, self.three_g[id as usize]);
        state.eps_p += d;
        (h.yield_stress(state.eps_p) / s_trial).min(1.0)
    }
}

impl<D: Dim, H: Hardening> ResponseFunction<D> for VonMisesWilkins<H> {
    type State = PlasticState;
    const HAS_CORRECTION: bool = true;

    #[inline]
    fn materials(&self) -> usize {
        self.materials.len()
    }

    #[inline]
    fn elastic(&self, id: u16) -> &IsotropicElastic {
        &self.materials[id as usize].elastic
    }

    /// `M` of the radial return of `trial` ([`VonMisesWilkins::radial_return`] on
    /// `trial.von_mises()`); rate-independent (`dt` unused).
    #[inline]
    fn return_factor(&self, id: u16, trial: &D::Sym, state: &mut PlasticState, _dt: Real) -> Real {
        self.radial_return(id, trial.von_mises(), state)
    }

    const PLANE_STRESS: bool = true;

    /// The plane-stress return of `trial` ([`plane_stress_return`]): factor and pivot of
    /// the in-plane stress that keep `sigma_zz = 0`.
    #[inline]
    fn plane_stress_return(
        &self,
        id: u16,
        trial: &D::Sym,
        state: &mut PlasticState,
        _dt: Real,
    ) -> (Real, Real) {
        let m = &self.materials[id as usize];
        let r = plane_stress_return(&m.elastic, &m.hardening, &trial.to_sym3(), state.eps_p);
        state.eps_p += r.plastic_strain;
        (r.factor, r.pivot)
    }

    #[inline]
    fn plastic_strain(state: &PlasticState) -> Real {
        state.eps_p
    }

    #[inline]
    fn yield_stress(&self, id: u16, state: &PlasticState) -> Option<Real> {
        Some(
            self.materials[id as usize]
                .hardening
                .yield_stress(state.eps_p),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plastic::hardening::{HardeningSlope, LinearHardening, PerfectlyPlastic};
    use crate::plastic::point::{
        aluminium, linear_10gpa, plane_strain_uniaxial_path, pure_shear_path, uniaxial_stress_path,
        Point,
    };
    use mca_core::math::{Sym2, Sym3, D2, D3};

    fn rel(a: Real, b: Real) -> Real {
        (a - b).abs() / b.abs()
    }

    /// Formulation 12.5: first yield, 1 % strain, unload, reload, reverse yield.
    #[test]
    fn uniaxial_stress_linear_hardening_12_5() {
        let al = aluminium();
        let eps_y = 200e6 / 70e9;
        let n = 1000; // strain increments of 1e-5
        let out = uniaxial_stress_path(al, linear_10gpa(), &[(0.01, n)]);
        // First yield at 200 MPa: last elastic point has sigma = E eps <= 200 MPa, first
        // plastic point follows sigma_y0 + E_t (eps - eps_y).
        let k = out.iter().position(|p| p.eps_p > 0.0).unwrap();
        let (a, b) = (&out[k - 1], &out[k]);
        assert!(a.strain <= eps_y && b.strain > eps_y);
        assert!(rel(a.sigma, 70e9 * a.strain) < 1e-9 && a.sigma <= 200e6);
        let et = 70e9 * 10e9 / 80e9;
        assert!(rel(b.sigma, 200e6 + et * (b.strain - eps_y)) < 1e-9);
        eprintln!(
            "first yield between {:.4} and {:.4} MPa",
            a.sigma / 1e6,
            b.sigma / 1e6
        );
        let p = out.last().unwrap();
        eprintln!(
            "eps = {:.4e}: sigma = {:.6} MPa, eps_p = {:.6e}, lateral = {:.6e}",
            p.strain,
            p.sigma / 1e6,
            p.eps_p,
            p.lateral
        );
        assert!(rel(p.strain, 0.01) < 1e-12);
        assert!(rel(p.sigma, 262.50e6) < 1e-8, "{}", p.sigma);
        assert!(rel(p.eps_p, 6.25e-3) < 1e-8, "{}", p.eps_p);
        assert!(rel(p.lateral, -4.25e-3) < 1e-8, "{}", p.lateral);

        // Unload to zero stress (slope E), reload to 1 % (elastic up to 262.5 MPa), then
        // reverse-load to compressive yield at -262.5 MPa (isotropic hardening).
        let du = -262.5e6 / 70e9;
        let out = uniaxial_stress_path(
            al,
            linear_10gpa(),
            &[(0.01, n), (du, 100), (-du, 100), (2.0 * du - 1e-4, 400)],
        );
        let unloaded = &out[n + 99];
        assert!(unloaded.sigma.abs() < 1e-3, "{}", unloaded.sigma);
        assert!(
            rel(unloaded.strain, 6.25e-3) < 1e-9,
            "residual {}",
            unloaded.strain
        );
        assert_eq!(unloaded.eps_p, out[n - 1].eps_p, "unloading is elastic");
        let reloaded = &out[n + 199];
        assert!(rel(reloaded.sigma, 262.5e6) < 1e-8 && reloaded.eps_p == out[n - 1].eps_p);
        let reverse = out[n + 200..]
            .iter()
            .position(|p| p.eps_p > 6.25e-3 + 1e-12);
        let r = &out[n + 200 + reverse.unwrap() - 1];
        assert!(
            r.sigma < 0.0 && r.sigma >= -262.5e6 - 1e-3 && r.sigma < -262.5e6 + 2.0 * 70e9 * 2e-5,
            "reverse yield near -262.5 MPa, last elastic at {}",
            r.sigma
        );
        let end = out.last().unwrap();
        eprintln!("reverse: sigma = {:.4} MPa", end.sigma / 1e6);
        assert!(end.sigma < -262.5e6);
    }

    /// Formulation 12.6: yield in pure shear at sigma_y0 / sqrt 3 and tangent G_t.
    #[test]
    fn pure_shear_12_6() {
        let al = aluminium();
        let g = al.shear();
        let tau_y = 200e6 / 3f64.sqrt();
        let gamma_y = tau_y / g;
        let out = pure_shear_path(al, linear_10gpa(), 5e-3, 5000);
        let k = out.iter().position(|p| p.eps_p > 0.0).unwrap();
        assert!(out[k - 1].sigma <= tau_y && out[k - 1].strain <= gamma_y);
        assert!(out[k].strain > gamma_y);
        let g_t = g * (10e9 / 3.0) / (g + 10e9 / 3.0);
        let p = out.last().unwrap();
        let expected = tau_y + g_t * (5e-3 - gamma_y);
        assert!(rel(p.sigma, expected) < 1e-9, "{} vs {expected}", p.sigma);
        let q = &out[out.len() - 501]; // gamma = 4.5e-3 > gamma_y
        let measured = (p.sigma - q.sigma) / (p.strain - q.strain);
        eprintln!(
            "pure shear: tau_y = {:.4} MPa (gamma_y = {gamma_y:.5e}), tau(5e-3) = {:.4} MPa, \
             G_t = {:.4} GPa (analytic {:.4})",
            tau_y / 1e6,
            p.sigma / 1e6,
            measured / 1e9,
            g_t / 1e9
        );
        assert!((tau_y / 1e6 - 115.470).abs() < 5e-4);
        assert!((measured / 1e9 - 2.966).abs() < 5e-4);
        assert!(rel(measured, g_t) < 1e-6);
    }

    /// Formulation 12.5, plane strain (PE-3): first yield at sigma_y0 / sqrt(1 - nu + nu^2)
    /// through the 2D model (the `zz` component of `Sym2` enters the intensity).
    #[test]
    fn plane_strain_first_yield_2d() {
        let out = plane_strain_uniaxial_path(aluminium(), linear_10gpa(), 4e-3, 4000);
        let k = out.iter().position(|p| p.eps_p > 0.0).unwrap();
        let s_y = 200e6 / (1.0 - 0.3 + 0.09f64).sqrt();
        let (a, b) = (&out[k - 1], &out[k]);
        eprintln!(
            "PE-3 first yield between {:.4} and {:.4} MPa (analytic {:.4}); szz/sxx {:.4} -> {:.4}",
            a.sigma / 1e6,
            b.sigma / 1e6,
            s_y / 1e6,
            out[10].lateral,
            out.last().unwrap().lateral
        );
        assert!(a.sigma <= s_y && b.sigma > s_y && b.sigma - a.sigma < 0.1e6);
        assert!((s_y / 1e6 - 225.02).abs() < 5e-3);
        assert!((out[10].lateral - 0.3).abs() < 1e-9, "elastic szz/sxx = nu");
        let end = out.last().unwrap().lateral;
        assert!(end > 0.3 && end < 0.5, "szz/sxx rises towards 1/2: {end}");
    }

    #[test]
    fn hydrostatic_trial_never_yields() {
        let model = VonMisesWilkins::single(aluminium(), linear_10gpa()).unwrap();
        let mut s = PlasticState::default();
        for p in [-1e12, -5e9, 0.0, 3e8, 5e9, 1e12] {
            let m3 = <VonMisesWilkins<_> as ResponseFunction<D3>>::return_factor(
                &model,
                0,
                &Sym3::isotropic(p),
                &mut s,
                1e-7,
            );
            let m2 = <VonMisesWilkins<_> as ResponseFunction<D2>>::return_factor(
                &model,
                0,
                &Sym2::isotropic(p),
                &mut s,
                1e-7,
            );
            assert_eq!((m3, m2, s.eps_p), (1.0, 1.0, 0.0), "p = {p}");
        }
        // A strain path of pure volume change: stress stays isotropic, no yield.
        let mut pt = Point::<PlasticState>::default();
        for _ in 0..100 {
            let m = pt.step::<D3, _>(&model, Sym3::isotropic(-1e-3));
            assert_eq!(m, 1.0);
        }
        assert!(pt.sigma.von_mises() < 1e-3 && pt.state.eps_p == 0.0);
        assert!(rel(pt.sigma.mean(), -0.1 * 3.0 * aluminium().bulk()) < 1e-12);
    }

    #[test]
    fn two_and_three_d_agree_and_state_is_reported() {
        let al = aluminium();
        let model = VonMisesWilkins::new(vec![
            PlasticMaterial::new(al, linear_10gpa().into()),
            PlasticMaterial::new(al, PerfectlyPlastic::new(100e6).unwrap().into()),
        ])
        .unwrap();
        assert_eq!(
            <VonMisesWilkins as ResponseFunction<D3>>::materials(&model),
            2
        );
        const { assert!(<VonMisesWilkins as ResponseFunction<D3>>::HAS_CORRECTION) };
        let t3 = Sym3::new(300e6, 50e6, 80e6, 40e6, 0.0, 0.0);
        let t2 = Sym2::new(300e6, 50e6, 80e6, 40e6);
        for id in 0..2u16 {
            let (mut s3, mut s2) = (PlasticState::default(), PlasticState::default());
            let m3 = ResponseFunction::<D3>::return_factor(&model, id, &t3, &mut s3, 0.0);
            let m2 = ResponseFunction::<D2>::return_factor(&model, id, &t2, &mut s2, 0.0);
            assert_eq!((m3, s3), (m2, s2));
            assert!(m3 > 0.0 && m3 < 1.0);
            // The returned intensity is the new yield stress.
            let sy = ResponseFunction::<D3>::yield_stress(&model, id, &s3).unwrap();
            assert!(rel(m3 * t3.von_mises(), sy) < 1e-14);
            assert_eq!(
                <VonMisesWilkins as ResponseFunction<D3>>::plastic_strain(&s3),
                s3.eps_p
            );
            // Linear: (s_tr - sigma_y0) / (3G + H); perfect: (s_tr - sigma_y0) / 3G.
            let h = if id == 0 { 10e9 } else { 0.0 };
            let sy0 = if id == 0 { 200e6 } else { 100e6 };
            let d = (t3.von_mises() - sy0) / (3.0 * al.shear() + h);
            assert!(rel(s3.eps_p, d) < 1e-12);
        }
        assert_eq!(ResponseFunction::<D3>::elastic(&model, 1), &al);
    }

    #[test]
    fn refuses_bad_tables() {
        let al = aluminium();
        assert!(VonMisesWilkins::<LinearHardening>::new(vec![]).is_err());
        let mut bad = al;
        bad.poisson = 0.5;
        assert!(VonMisesWilkins::single(bad, linear_10gpa()).is_err());
        let h = LinearHardening::new(200e6, HardeningSlope::Tangent(10e9), &al).unwrap();
        assert!(VonMisesWilkins::single(al, h).is_ok());
    }
}
