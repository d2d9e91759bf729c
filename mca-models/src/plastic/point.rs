//! A strain-driven material-point integrator for response functions: the continuum
//! reference of the model's unit tests and of the plane-strain post-yield slope of
//! `mca verify` (which has no closed form).
//!
//! Each increment: elastic trial `sigma^tr = sigma_n + 2 G d eps + lambda tr(d eps) I`,
//! then the radial return of the deviator by `M = return_factor(sigma^tr)`:
//! `sigma_{n+1} = p I + M (sigma^tr - p I)`, `p = tr(sigma^tr) / 3`. Uniaxial paths
//! iterate the lateral strain increment (secant) until the lateral stress vanishes.

use super::hardening::Hardening;
#[cfg(test)]
use super::hardening::LinearHardening;
use super::von_mises::{PlasticState, VonMisesWilkins};
use mca_core::material::IsotropicElastic;
use mca_core::math::{Dim, Real, Sym3, SymTensor, D2, D3};
use mca_core::response::ResponseFunction;

/// The aluminium of formulation 12: `E = 70 GPa`, `nu = 0.3`, `rho = 2700 kg/m^3`.
#[cfg(test)]
pub(crate) fn aluminium() -> IsotropicElastic {
    IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap()
}

/// `sigma_y0 = 200 MPa`, `H = 10 GPa`.
#[cfg(test)]
pub(crate) fn linear_10gpa() -> LinearHardening {
    LinearHardening::with_plastic_modulus(200e6, 10e9).unwrap()
}

/// A material point: stress (Pa) and internal state.
#[derive(Clone, Copy, Debug, Default)]
pub struct Point<S> {
    /// Stress, Pa.
    pub sigma: Sym3,
    /// Internal state of the response function.
    pub state: S,
}

impl<S: Copy> Point<S> {
    /// One strain increment `deps` for material 0 of `model`; returns `M`.
    pub fn step<D: Dim, R: ResponseFunction<D, State = S>>(
        &mut self,
        model: &R,
        deps: Sym3,
    ) -> Real {
        let el = model.elastic(0);
        let dsig = deps * (2.0 * el.shear()) + Sym3::isotropic(el.lambda() * deps.trace());
        let trial = self.sigma + dsig;
        let m = model.return_factor(0, &D::Sym::from_sym3(&trial), &mut self.state, 0.0);
        let p = Sym3::isotropic(trial.mean());
        self.sigma = p + (trial - p) * m;
        m
    }
}

/// One recorded point of a path.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Driving total strain (`eps_xx`, or engineering `gamma_xy`).
    pub strain: Real,
    /// Driven stress component (`sigma_xx` or `tau_xy`), Pa.
    pub sigma: Real,
    /// Equivalent plastic strain.
    pub eps_p: Real,
    /// Uniaxial stress: total lateral strain; plane strain: `sigma_zz / sigma_xx`.
    pub lateral: Real,
}

/// Secant iteration for the lateral increment `g` making `lat_stress(g) = 0`.
fn solve_lateral(mut g: Real, lat_stress: impl Fn(Real) -> Real) -> Real {
    let mut g1 = g * (1.0 + 1e-4) + 1e-12;
    let (mut f0, mut f1) = (lat_stress(g), lat_stress(g1));
    for _ in 0..60 {
        if f1.abs() < 1e-6 || f1 == f0 {
            break;
        }
        let g2 = g1 - f1 * (g1 - g) / (f1 - f0);
        (g, f0) = (g1, f1);
        g1 = g2;
        f1 = lat_stress(g1);
    }
    g1
}

/// Uniaxial stress (`sigma_yy = sigma_zz = 0`) along legs `(total d eps_xx, increments)`.
pub fn uniaxial_stress_path<H: Hardening>(
    el: IsotropicElastic,
    h: H,
    legs: &[(Real, usize)],
) -> Vec<Sample> {
    let model = VonMisesWilkins::single(el, h).unwrap();
    let mut pt = Point::<PlasticState>::default();
    let (mut ex, mut lat, mut out) = (0.0, 0.0, Vec::new());
    let mut g = -el.poisson * legs[0].0 / legs[0].1 as Real;
    for &(total, n) in legs {
        let dx = total / n as Real;
        for _ in 0..n {
            let deps = |g: Real| Sym3::new(dx, g, g, 0.0, 0.0, 0.0);
            g = solve_lateral(g, |g| {
                let mut q = pt;
                q.step::<D3, _>(&model, deps(g));
                q.sigma.c[1]
            });
            pt.step::<D3, _>(&model, deps(g));
            ex += dx;
            lat += g;
            out.push(Sample {
                strain: ex,
                sigma: pt.sigma.c[0],
                eps_p: pt.state.eps_p,
                lateral: lat,
            });
        }
    }
    out
}

/// Pure shear to engineering strain `gamma` in `n` equal increments.
pub fn pure_shear_path<H: Hardening>(
    el: IsotropicElastic,
    h: H,
    gamma: Real,
    n: usize,
) -> Vec<Sample> {
    let model = VonMisesWilkins::single(el, h).unwrap();
    let mut pt = Point::<PlasticState>::default();
    let dg = gamma / n as Real;
    (1..=n)
        .map(|k| {
            pt.step::<D3, _>(&model, Sym3::new(0.0, 0.0, 0.0, 0.5 * dg, 0.0, 0.0));
            Sample {
                strain: k as Real * dg,
                sigma: pt.sigma.c[3],
                eps_p: pt.state.eps_p,
                lateral: 0.0,
            }
        })
        .collect()
}

/// Plane-strain uniaxial stress (`eps_zz = 0`, `sigma_yy = 0`) through the 2D model.
pub fn plane_strain_uniaxial_path<H: Hardening>(
    el: IsotropicElastic,
    h: H,
    eps: Real,
    n: usize,
) -> Vec<Sample> {
    let model = VonMisesWilkins::single(el, h).unwrap();
    let mut pt = Point::<PlasticState>::default();
    let dx = eps / n as Real;
    let mut g = -el.poisson / (1.0 - el.poisson) * dx;
    (1..=n)
        .map(|k| {
            let deps = |g: Real| Sym3::new(dx, g, 0.0, 0.0, 0.0, 0.0);
            g = solve_lateral(g, |g| {
                let mut q = pt;
                q.step::<D2, _>(&model, deps(g));
                q.sigma.c[1]
            });
            pt.step::<D2, _>(&model, deps(g));
            let s = pt.sigma;
            Sample {
                strain: k as Real * dx,
                sigma: s.c[0],
                eps_p: pt.state.eps_p,
                lateral: s.c[2] / s.c[0],
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_strain_elastic_slope_and_first_yield() {
        let el = aluminium();
        let curve = plane_strain_uniaxial_path(el, linear_10gpa(), 0.01, 4000);
        let (nu, sy0) = (el.poisson, 200e6);
        let e_ps = el.young / (1.0 - nu * nu);
        // Elastic part: E / (1 - nu^2).
        let (e, s) = (curve[10].strain, curve[10].sigma);
        assert!((s / e / e_ps - 1.0).abs() < 1e-9, "elastic slope {}", s / e);
        // First yield of sigma_zz = nu sigma_xx: sigma_y0 / sqrt(1 - nu + nu^2).
        let sy = sy0 / (1.0 - nu + nu * nu).sqrt();
        let k = curve
            .iter()
            .position(|p| p.sigma > 0.0 && p.sigma / p.strain < 0.999 * e_ps);
        let first = curve[k.expect("yields") - 1];
        let (e_y, s_y) = (first.strain, first.sigma);
        assert!(
            (s_y / sy - 1.0).abs() < 2e-3,
            "first yield {s_y} against {sy}"
        );
        assert!((e_y * e_ps / sy - 1.0).abs() < 2e-3);
    }

    #[test]
    fn post_yield_slope_lies_between_uniaxial_stress_and_rigid_plastic_flow() {
        // Plane strain is stiffer after yield than uniaxial stress (`E H / (E + H)`),
        // and softer than rigid-plastic incompressible flow (`sigma_zz = sigma_xx / 2`,
        // slope `4 H / 3`), early and late.
        let (e, h) = (aluminium().young, 10e9);
        let slope = |c: &[Sample], k: usize| {
            (c[k].sigma - c[k - 100].sigma) / (c[k].strain - c[k - 100].strain)
        };
        let curve = plane_strain_uniaxial_path(aluminium(), linear_10gpa(), 0.5, 20000);
        let (early, late) = (slope(&curve, 400), slope(&curve, curve.len() - 1));
        let (lo, hi) = (e * h / (e + h), 4.0 / 3.0 * h);
        for slope in [early, late] {
            assert!(lo < slope && slope < hi, "{lo} < {slope} < {hi}");
        }
    }
}
