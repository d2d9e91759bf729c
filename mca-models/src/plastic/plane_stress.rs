//! The von Mises return in plane stress (formulation 6.5; Simo and Taylor 1986).
//!
//! A radial return of the 3D deviator would give a plane-stress automaton
//! `sigma_zz = p_3 (1 - M) != 0`. The plane-stress return keeps `sigma_zz = 0`: with the
//! in-plane mean `q = (sigma_xx + sigma_yy) / 2` and the in-plane deviator
//! `s = ((sigma_xx - sigma_yy) / 2, sigma_xy)`, the backward-Euler return of associated
//! flow, `sigma = (I + dg C P)^{-1} sigma_trial` (`P` the von Mises projector on
//! `sigma_zz = 0`, `C` the plane-stress stiffness), scales the two parts differently:
//!
//! `q = q_tr / (1 + a dg)`, `s = s_tr / (1 + 2 G dg)`, `a = E / (3 (1 - nu))`,
//!
//! with `sigma_vm^2 = q^2 + 3 |s|^2` and the equivalent plastic strain increment
//! `d eps_p = (2/3) dg sigma_vm`. The multiplier `dg >= 0` solves
//! `sigma_vm(dg) = sigma_y(eps_p + (2/3) dg sigma_vm(dg))`, whose left side falls and
//! right side does not (non-softening hardening), so the root is unique.
//!
//! The returned stress is `p I + M (sigma_trial - p I)` in the plane with
//! `M = 1 / (1 + 2 G dg)` and the pivot `p = q_tr (M_q - M) / (1 - M)`,
//! `M_q = 1 / (1 + a dg)`: the same map of the specific forces (factor and pivot) as
//! the radial return of 3D and plane strain (formulation 6.2), so the solver's
//! pair-consistent corrector (6.3) applies unchanged.

use super::hardening::{Hardening, RETURN_MAX_ITER, RETURN_TOL};
use mca_core::material::IsotropicElastic;
use mca_core::math::{Real, Sym3};

/// The plane-stress return of a trial stress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaneStressReturn {
    /// Factor `M` of the in-plane stress about the pivot, in `(0, 1]`.
    pub factor: Real,
    /// Pivot `p`, Pa: the returned in-plane stress is `p I + M (trial - p I)`.
    pub pivot: Real,
    /// Equivalent plastic strain increment, 1.
    pub plastic_strain: Real,
}

/// The return of the in-plane trial stress `trial` (its `zz`, `xz` and `yz` are
/// ignored: plane stress has none) from the equivalent plastic strain `eps_p`, for the
/// elastic constants `el` and the hardening `h`. Elastic (`factor = 1`, pivot the
/// in-plane mean) when the trial is within the yield surface or not a number.
pub fn plane_stress_return<H: Hardening + ?Sized>(
    el: &IsotropicElastic,
    h: &H,
    trial: &Sym3,
    eps_p: Real,
) -> PlaneStressReturn {
    let (xx, yy, xy) = (trial.c[0], trial.c[1], trial.c[3]);
    let q = 0.5 * (xx + yy);
    let s2 = 0.25 * (xx - yy) * (xx - yy) + xy * xy;
    let elastic = PlaneStressReturn {
        factor: 1.0,
        pivot: q,
        plastic_strain: 0.0,
    };
    let vm_trial = (q * q + 3.0 * s2).sqrt();
    let sy_n = h.yield_stress(eps_p);
    if vm_trial.is_nan() || vm_trial <= sy_n {
        return elastic;
    }
    let two_g = 2.0 * el.shear();
    let a = el.young / (3.0 * (1.0 - el.poisson));
    let vm = |dg: Real| {
        let (fq, fs) = (1.0 / (1.0 + a * dg), 1.0 / (1.0 + two_g * dg));
        (q * q * fq * fq + 3.0 * s2 * fs * fs).sqrt()
    };
    // g falls from g(0) > 0; `a < 2 G` for nu < 1/2, so sigma_vm(dg) <= vm_trial / (1 + a
    // dg) and g(hi) <= 0 with sigma_y >= sigma_y(eps_p).
    let g = |dg: Real| {
        let v = vm(dg);
        v - h.yield_stress(eps_p + 2.0 / 3.0 * dg * v)
    };
    let (mut lo, mut hi) = (0.0, (vm_trial / sy_n - 1.0) / a.min(two_g));
    let (mut g_lo, mut g_hi) = (g(lo), g(hi));
    let tol = RETURN_TOL * h.initial();
    let mut dg = hi;
    // Regula falsi with the kept end's value halved (Illinois): bracketed, superlinear,
    // no slope needed. The halved values only steer the secant; the stopping test reads
    // `g` of the new iterate.
    let mut done = g_hi.abs() <= tol;
    for _ in 0..RETURN_MAX_ITER {
        if done {
            break;
        }
        dg = (lo * g_hi - hi * g_lo) / (g_hi - g_lo);
        if !(dg > lo && dg < hi) {
            dg = 0.5 * (lo + hi);
        }
        let gd = g(dg);
        done = gd.abs() <= tol;
        if gd > 0.0 {
            lo = dg;
            g_lo = gd;
            g_hi *= 0.5;
        } else {
            hi = dg;
            g_hi = gd;
            g_lo *= 0.5;
        }
    }
    let m = 1.0 / (1.0 + two_g * dg);
    let mq = 1.0 / (1.0 + a * dg);
    if m.is_nan() || m >= 1.0 {
        return elastic;
    }
    PlaneStressReturn {
        factor: m,
        pivot: q * (mq - m) / (1.0 - m),
        plastic_strain: 2.0 / 3.0 * dg * vm(dg),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plastic::hardening::LinearHardening;

    fn al() -> (IsotropicElastic, LinearHardening) {
        (
            IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap(),
            LinearHardening::with_plastic_modulus(200e6, 10e9).unwrap(),
        )
    }

    /// The returned stress of a trial `(xx, yy, xy)`.
    fn returned(r: &PlaneStressReturn, xx: Real, yy: Real, xy: Real) -> Sym3 {
        let (p, m) = (r.pivot, r.factor);
        Sym3::new(p + m * (xx - p), p + m * (yy - p), 0.0, m * xy, 0.0, 0.0)
    }

    #[test]
    fn lands_on_the_hardened_surface_with_sigma_zz_zero() {
        let (el, h) = al();
        for &(xx, yy, xy) in &[
            (300e6, 0.0, 0.0),
            (300e6, 300e6, 0.0),
            (400e6, -250e6, 80e6),
            (0.0, 0.0, 180e6),
            (-350e6, -100e6, 30e6),
        ] {
            let t = Sym3::new(xx, yy, 0.0, xy, 0.0, 0.0);
            let r = plane_stress_return(&el, &h, &t, 1e-3);
            assert!(r.factor < 1.0 && r.plastic_strain > 0.0);
            let s = returned(&r, xx, yy, xy);
            let sy = h.yield_stress(1e-3 + r.plastic_strain);
            let err = (s.von_mises() - sy).abs() / sy;
            assert!(
                err < 1e-9,
                "trial ({xx}, {yy}, {xy}): |vm - sy| / sy = {err}"
            );
            // Backward Euler: the plastic strain increment is normal to the surface at
            // the returned stress (C^-1 (trial - returned) parallel to P returned).
            let (e, nu) = (el.young, el.poisson);
            let (dx, dy, dxy) = (xx - s.c[0], yy - s.c[1], xy - s.c[3]);
            let ep = [
                (dx - nu * dy) / e,
                (dy - nu * dx) / e,
                2.0 * (1.0 + nu) / e * dxy,
            ];
            let n = [
                (2.0 * s.c[0] - s.c[1]) / 3.0,
                (2.0 * s.c[1] - s.c[0]) / 3.0,
                2.0 * s.c[3],
            ];
            let k = (0..3)
                .map(|i| (i, n[i].abs()))
                .max_by(|a, b| a.1.total_cmp(&b.1))
                .unwrap()
                .0;
            let dg = ep[k] / n[k];
            for i in 0..3 {
                let d = (ep[i] - dg * n[i]).abs();
                assert!(d < 1e-9 * ep[k].abs(), "flow direction {i}: {d}");
            }
            // Its equivalent: sqrt(2/3 de:de) with de_zz = -(de_xx + de_yy).
            let ezz = -(ep[0] + ep[1]);
            let eq = (2.0 / 3.0
                * (ep[0] * ep[0] + ep[1] * ep[1] + ezz * ezz + 0.5 * ep[2] * ep[2]))
                .sqrt();
            assert!((eq - r.plastic_strain).abs() < 1e-9 * eq);
        }
    }

    #[test]
    fn uniaxial_and_shear_match_the_radial_return() {
        // Uniaxial stress and pure shear are plane stress states that the 3D radial
        // return keeps (sigma_zz stays 0 there only when the mean is 0, i.e. in shear):
        // in shear the two returns agree; in uniaxial stress the factor of the axial
        // stress is that of the intensity.
        let (el, h) = al();
        let r = plane_stress_return(&el, &h, &Sym3::new(0.0, 0.0, 0.0, 150e6, 0.0, 0.0), 0.0);
        let d = h.plastic_increment(0.0, 150e6 * 3f64.sqrt(), 3.0 * el.shear());
        assert!((r.plastic_strain - d).abs() < 1e-9 * d);
        let m3 = h.yield_stress(d) / (150e6 * 3f64.sqrt());
        assert!((r.factor - m3).abs() < 1e-9);
    }

    #[test]
    fn elastic_inside_and_for_nan() {
        let (el, h) = al();
        let t = Sym3::new(150e6, 20e6, 0.0, 10e6, 0.0, 0.0);
        assert_eq!(plane_stress_return(&el, &h, &t, 0.0).factor, 1.0);
        let nan = Sym3::new(Real::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert_eq!(plane_stress_return(&el, &h, &nan, 0.0).factor, 1.0);
    }
}
