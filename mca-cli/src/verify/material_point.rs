//! The reference of the plane-strain post-yield slope: one continuum material point,
//! von Mises with linear isotropic hardening and the radial return, driven by the
//! strain path of the plane-strain tension case. The axial strain grows in equal
//! increments; the in-plane lateral strain is the one that keeps the lateral stress at
//! zero; the out-of-plane strain stays zero. Plane strain has no closed form after
//! yield (the out-of-plane stress keeps changing), so this numerical integration is
//! what the lattice's slope is checked against.

/// Elastic-plastic material: Young's modulus (Pa), Poisson's ratio, initial yield stress
/// (Pa) and plastic modulus `H` (Pa, `sigma_y = sigma_y0 + H eps_p`).
#[derive(Clone, Copy, Debug)]
pub struct Material {
    pub young: f64,
    pub nu: f64,
    pub yield_stress: f64,
    pub plastic_modulus: f64,
}

/// Principal stresses `[axial, lateral, out-of-plane]` (Pa) after the elastic trial of
/// the strain increment `de` from `s`, returned to the yield surface of the plastic
/// strain `ep`; with the new plastic strain.
fn step(m: &Material, s: [f64; 3], ep: f64, de: [f64; 3]) -> ([f64; 3], f64) {
    let g = m.young / (2.0 * (1.0 + m.nu));
    let lambda = m.young * m.nu / ((1.0 + m.nu) * (1.0 - 2.0 * m.nu));
    let tr = de[0] + de[1] + de[2];
    let trial: [f64; 3] = std::array::from_fn(|k| s[k] + lambda * tr + 2.0 * g * de[k]);
    let p = (trial[0] + trial[1] + trial[2]) / 3.0;
    let dev = trial.map(|t| t - p);
    let q = (1.5 * dev.iter().map(|d| d * d).sum::<f64>()).sqrt();
    let f = q - (m.yield_stress + m.plastic_modulus * ep);
    if f <= 0.0 {
        return (trial, ep);
    }
    let dl = f / (3.0 * g + m.plastic_modulus);
    let scale = 1.0 - 3.0 * g * dl / q;
    (dev.map(|d| p + d * scale), ep + dl)
}

/// The axial stress-strain curve `(strain, stress)` (1, Pa) of the material point in
/// plane-strain uniaxial tension to `peak` in `steps` increments, from the unloaded
/// state.
pub fn plane_strain_tension(m: &Material, peak: f64, steps: usize) -> Vec<(f64, f64)> {
    let mut s = [0.0; 3];
    let mut ep = 0.0;
    let mut out = Vec::with_capacity(steps);
    let dx = peak / steps as f64;
    for k in 1..=steps {
        // The lateral increment with zero lateral stress, by bisection: the lateral
        // stress falls as the lateral increment does, and changes sign between `-dx`
        // (beyond incompressible flow) and `0` for a tensile axial increment.
        let lateral = |dy: f64| step(m, s, ep, [dx, dy, 0.0]).0[1];
        let (mut lo, mut hi) = (-dx, 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid == lo || mid == hi {
                break;
            }
            if lateral(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        (s, ep) = step(m, s, ep, [dx, 0.5 * (lo + hi), 0.0]);
        out.push((k as f64 * dx, s[0]));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const AL: Material = Material {
        young: 70e9,
        nu: 0.3,
        yield_stress: 200e6,
        plastic_modulus: 10e9,
    };

    #[test]
    fn elastic_slope_first_yield_and_zero_lateral_stress() {
        let curve = plane_strain_tension(&AL, 0.01, 4000);
        let e_ps = AL.young / (1.0 - AL.nu * AL.nu);
        // Elastic part: E / (1 - nu^2).
        let (e, s) = curve[10];
        assert!((s / e / e_ps - 1.0).abs() < 1e-9, "elastic slope {}", s / e);
        // First yield of sigma_zz = nu sigma_xx: sigma_y0 / sqrt(1 - nu + nu^2).
        let sy = AL.yield_stress / (1.0 - AL.nu + AL.nu * AL.nu).sqrt();
        let k = curve
            .iter()
            .position(|p| p.1 > 0.0 && p.1 / p.0 < 0.999 * e_ps);
        let (e_y, s_y) = curve[k.expect("yields") - 1];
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
        let (e, h) = (AL.young, AL.plastic_modulus);
        let slope = |c: &[(f64, f64)], k: usize| (c[k].1 - c[k - 100].1) / (c[k].0 - c[k - 100].0);
        let curve = plane_strain_tension(&AL, 0.5, 20000);
        let (early, late) = (slope(&curve, 400), slope(&curve, curve.len() - 1));
        let (lo, hi) = (e * h / (e + h), 4.0 / 3.0 * h);
        for slope in [early, late] {
            assert!(lo < slope && slope < hi, "{lo} < {slope} < {hi}");
        }
    }
}
