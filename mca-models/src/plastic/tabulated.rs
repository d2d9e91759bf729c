//! [`Tabulated`]: a piecewise-linear hardening curve read from points or CSV text
//! (formulation 6.4).

use super::hardening::Hardening;
use mca_core::error::{Error, Result};
use mca_core::math::Real;

/// Piecewise-linear hardening through points `(eps_p_k, sigma_y_k)`.
///
/// `sigma_y(eps_p) = sigma_k + H_k (eps_p - eps_k)` on `[eps_k, eps_{k+1})` with
/// `H_k = (sigma_{k+1} - sigma_k) / (eps_{k+1} - eps_k)`; beyond the last point the last
/// segment is continued (constant extrapolation of the last slope). Validated: at least
/// two points, `eps_0 = 0`, `eps_k` strictly increasing, `sigma_k` finite, `sigma_0 > 0`
/// and non-decreasing (no softening, Q9). Strains are dimensionless, stresses in Pa.
///
/// The return equation (6.1) is solved exactly by walking the segments (on segment `k`,
/// `d = (s_tr - sigma_k - H_k (eps_n - eps_k)) / (3G + H_k)`), so no iteration is needed.
#[derive(Clone, Debug, PartialEq)]
pub struct Tabulated {
    eps: Vec<Real>,
    sigma: Vec<Real>,
    /// `H_k` of segment `k` (`len - 1` entries).
    slope: Vec<Real>,
}

const WHAT: &str = "hardening table";

impl Tabulated {
    /// From points `(eps_p, sigma_y)` (dimensionless, Pa); errors name the 1-based point.
    pub fn new(points: Vec<(Real, Real)>) -> Result<Self> {
        let labels: Vec<String> = (1..=points.len()).map(|k| format!("point {k}")).collect();
        Self::validated(points, &labels)
    }

    /// From CSV text: two columns `eps_p, sigma_y` (sigma in Pa) separated by a comma, a
    /// semicolon or whitespace; blank lines and lines starting with `#` are skipped; the
    /// first remaining line may be a header (no numeric field). Errors name the 1-based
    /// line of the offending row.
    pub fn from_csv(text: &str) -> Result<Self> {
        let mut points = Vec::new();
        let mut labels = Vec::new();
        let mut first = true;
        for (k, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = if line.contains(',') {
                line.split(',').map(str::trim).collect()
            } else if line.contains(';') {
                line.split(';').map(str::trim).collect()
            } else {
                line.split_whitespace().collect()
            };
            let nums: Vec<Option<Real>> = fields.iter().map(|f| f.parse().ok()).collect();
            let is_first = std::mem::replace(&mut first, false);
            if is_first && nums.iter().all(Option::is_none) {
                continue; // header
            }
            let label = format!("line {}", k + 1);
            match nums.as_slice() {
                [Some(e), Some(s)] => {
                    points.push((*e, *s));
                    labels.push(label);
                }
                [_, _] => {
                    let bad = fields
                        .iter()
                        .zip(&nums)
                        .find(|(_, n)| n.is_none())
                        .map_or("", |(f, _)| *f);
                    return Err(err(&label, format!("`{bad}` is not a number in `{line}`")));
                }
                _ => {
                    return Err(err(
                        &label,
                        format!(
                            "expected two columns `eps_p, sigma_y`, found {} in `{line}`",
                            fields.len()
                        ),
                    ))
                }
            }
        }
        Self::validated(points, &labels)
    }

    fn validated(points: Vec<(Real, Real)>, labels: &[String]) -> Result<Self> {
        if points.len() < 2 {
            return Err(Error::Invalid {
                what: WHAT.into(),
                why: format!(
                    "{} point(s); at least two are needed (use perfect plasticity for a \
                     constant yield stress)",
                    points.len()
                ),
            });
        }
        for (k, &(e, s)) in points.iter().enumerate() {
            let l = &labels[k];
            if !(e.is_finite() && s.is_finite()) {
                return Err(err(l, format!("non-finite value ({e}, {s})")));
            }
            if k == 0 {
                if e != 0.0 {
                    return Err(err(l, format!("eps_p = {e}; the table must start at 0")));
                }
                if s <= 0.0 {
                    return Err(err(l, format!("sigma_y0 = {s} Pa; it must be > 0")));
                }
                continue;
            }
            let (ep, sp) = points[k - 1];
            if e <= ep {
                return Err(err(
                    l,
                    format!("eps_p = {e} is not greater than the previous {ep}; it must increase"),
                ));
            }
            if s < sp {
                return Err(err(
                    l,
                    format!(
                        "sigma_y = {s} Pa is below the previous {sp} Pa; softening is not \
                         supported"
                    ),
                ));
            }
        }
        let (eps, sigma): (Vec<Real>, Vec<Real>) = points.into_iter().unzip();
        let slope = eps
            .windows(2)
            .zip(sigma.windows(2))
            .map(|(e, s)| (s[1] - s[0]) / (e[1] - e[0]))
            .collect();
        Ok(Tabulated { eps, sigma, slope })
    }

    /// The points `(eps_p, sigma_y)`.
    pub fn points(&self) -> impl Iterator<Item = (Real, Real)> + '_ {
        self.eps.iter().copied().zip(self.sigma.iter().copied())
    }

    /// Index of the segment holding `eps_p` (right-continuous; the last one beyond).
    #[inline]
    fn segment(&self, eps_p: Real) -> usize {
        let k = self.eps.partition_point(|&e| e <= eps_p);
        k.saturating_sub(1).min(self.slope.len() - 1)
    }
}

fn err(label: &str, why: String) -> Error {
    Error::Invalid {
        what: format!("{WHAT} {label}"),
        why,
    }
}

impl Hardening for Tabulated {
    #[inline]
    fn yield_stress(&self, eps_p: Real) -> Real {
        let eps_p = eps_p.max(0.0);
        let k = self.segment(eps_p);
        self.sigma[k] + self.slope[k] * (eps_p - self.eps[k])
    }
    #[inline]
    fn slope(&self, eps_p: Real) -> Real {
        self.slope[self.segment(eps_p.max(0.0))]
    }
    #[inline]
    fn initial(&self) -> Real {
        self.sigma[0]
    }
    /// Exact: the first segment (from the one holding `eps_p`) whose local root lies in it.
    fn plastic_increment(&self, eps_p: Real, s_trial: Real, three_g: Real) -> Real {
        let eps_p = eps_p.max(0.0);
        let last = self.slope.len() - 1;
        let mut k = self.segment(eps_p);
        loop {
            let h = self.slope[k];
            let d = (s_trial - self.sigma[k] - h * (eps_p - self.eps[k])) / (three_g + h);
            if k == last || eps_p + d <= self.eps[k + 1] {
                return d.max(0.0);
            }
            k += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plastic::hardening::newton_return;
    use crate::plastic::point::{aluminium, uniaxial_stress_path};

    fn table() -> Tabulated {
        Tabulated::new(vec![(0.0, 200e6), (0.01, 300e6), (0.05, 400e6)]).unwrap()
    }

    #[test]
    fn interpolates_and_extrapolates_the_last_slope() {
        let t = table();
        assert_eq!(t.initial(), 200e6);
        assert_eq!(t.yield_stress(0.0), 200e6);
        assert!((t.yield_stress(0.005) - 250e6).abs() < 1e-6);
        assert!((t.yield_stress(0.01) - 300e6).abs() < 1e-6);
        assert!((t.yield_stress(0.03) - 350e6).abs() < 1e-6);
        assert!((t.yield_stress(0.05) - 400e6).abs() < 1e-6);
        assert!((t.yield_stress(0.09) - 500e6).abs() < 1e-6);
        assert_eq!(t.slope(0.0), 10e9);
        assert_eq!(t.slope(0.01), 2.5e9, "right derivative at the kink");
        assert_eq!(t.slope(1.0), 2.5e9);
        assert_eq!(t.points().count(), 3);
    }

    #[test]
    fn segment_walk_matches_newton_across_kinks() {
        let t = table();
        let three_g = 3.0 * aluminium().shear();
        for (eps_n, s_tr) in [(0.0, 210e6), (0.0, 1.2e9), (0.004, 900e6), (0.02, 5e9)] {
            let d = t.plastic_increment(eps_n, s_tr, three_g);
            let g = s_tr - three_g * d - t.yield_stress(eps_n + d);
            assert!(g.abs() < 1e-6, "({eps_n}, {s_tr}): g = {g}");
            let dn = newton_return(&t, eps_n, s_tr, three_g);
            assert!(((d - dn) * three_g).abs() < 2e-10 * 200e6);
        }
    }

    #[test]
    fn linear_table_reproduces_linear_hardening() {
        let csv = "eps_p,sigma_y\n0,200e6\n0.1,1200e6\n";
        let t = Tabulated::from_csv(csv).unwrap();
        let out = uniaxial_stress_path(aluminium(), t, &[(0.01, 200)]);
        let last = out.last().unwrap();
        assert!((last.sigma - 262.5e6).abs() < 1.0, "{}", last.sigma);
        assert!((last.eps_p - 6.25e-3).abs() < 1e-10);
    }

    #[test]
    fn csv_formats() {
        let a = Tabulated::from_csv("# comment\n\neps_p;sigma_y\n0;2\n 1 ; 3\n").unwrap();
        let b = Tabulated::from_csv("0 2\n1\t3\n").unwrap();
        let c = Tabulated::from_csv("0, 2\r\n1, 3\r\n").unwrap();
        assert_eq!(a, b);
        assert_eq!(b, c);
        assert_eq!(a.yield_stress(0.5), 2.5);
    }

    fn csv_error(text: &str) -> String {
        Tabulated::from_csv(text).unwrap_err().to_string()
    }

    #[test]
    fn csv_errors_name_the_line() {
        let e = csv_error("eps,sigma\n0,200e6\n0.01,2OOe6\n");
        assert!(
            e.contains("line 3") && e.contains("`2OOe6` is not a number"),
            "{e}"
        );
        let e = csv_error("eps,sigma\n0,200e6\n0.01,300e6,7\n");
        assert!(e.contains("line 3") && e.contains("two columns"), "{e}");
        let e = csv_error("0,200e6\n0.02,300e6\n0.01,400e6\n");
        assert!(e.contains("line 3") && e.contains("must increase"), "{e}");
        let e = csv_error("0,200e6\n0.02,300e6\n\n0.03,250e6\n");
        assert!(e.contains("line 4") && e.contains("softening"), "{e}");
        let e = csv_error("header\n0.001,200e6\n0.02,300e6\n");
        assert!(e.contains("line 2") && e.contains("start at 0"), "{e}");
        let e = csv_error("0,0\n1,3\n");
        assert!(e.contains("line 1") && e.contains("> 0"), "{e}");
        let e = csv_error("0,inf\n1,3\n");
        assert!(e.contains("line 1") && e.contains("non-finite"), "{e}");
        let e = csv_error("eps,sigma\n0,200e6\n");
        assert!(e.contains("at least two"), "{e}");
        let e = csv_error("0,200e6\nx,y\n");
        assert!(e.contains("line 2"), "a header is only allowed first: {e}");
        let e = Tabulated::new(vec![(0.0, 1.0), (0.0, 2.0)]).unwrap_err();
        assert!(e.to_string().contains("point 2"), "{e}");
    }
}
