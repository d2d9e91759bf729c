//! Isotropic hardening curves `sigma_y(eps_p)` and the scalar return equation (6.1).
//!
//! A [`Hardening`] gives the current uniaxial yield stress `sigma_y` (Pa) as a function of
//! the equivalent plastic strain `eps_p = sum sqrt(2/3 d eps^p : d eps^p)` (dimensionless)
//! and its slope, the plastic modulus `H = d sigma_y / d eps_p` (Pa). Curves must be
//! non-softening (`H >= 0`, open question Q9 of the formulation).
//!
//! Built-in curves (formulation 6.4):
//!
//! * [`PerfectlyPlastic`]: `sigma_y = sigma_y0`;
//! * [`LinearHardening`]: `sigma_y = sigma_y0 + H eps_p`, with `H` read from a slope of a
//!   stated kind ([`HardeningSlope`]: plastic modulus, uniaxial tangent modulus or the seed
//!   code's `E_h`);
//! * [`PowerLaw`]: `sigma_y = s0 + K (eps0 + eps_p)^n` (Ludwik with `eps0 = 0`, Swift with
//!   `s0 = 0`);
//! * [`Tabulated`]: piecewise-linear `(eps_p, sigma_y)` points;
//! * [`AnyHardening`]: any of the above behind one type (static dispatch by `match`), so
//!   one monomorphised model serves a scene mixing them.
//!
//! The return equation solved for `d = Delta eps_p >= 0` when the trial intensity
//! `s_tr` exceeds `sigma_y(eps_p_n)` is
//! `g(d) = s_tr - 3 G d - sigma_y(eps_p_n + d) = 0` (6.1); [`Hardening::plastic_increment`]
//! solves it (closed form for the linear curves, exact segment walk for tables, safeguarded
//! Newton [`newton_return`] otherwise).

use mca_core::error::{Error, Result};
use mca_core::material::IsotropicElastic;
use mca_core::math::Real;
use serde::{Deserialize, Serialize};

pub use super::tabulated::Tabulated;

/// Relative tolerance of the return equation: stop at `|g| <= RETURN_TOL * sigma_y0`
/// (formulation 6.1).
pub const RETURN_TOL: Real = 1e-10;

/// Iteration cap of [`newton_return`]; reached only for pathological curves, in which
/// case the best bracketed iterate is returned (no error).
pub const RETURN_MAX_ITER: usize = 100;

/// An isotropic hardening curve `sigma_y(eps_p)`.
///
/// Requirements: `sigma_y` continuous, finite, `> 0` and non-decreasing in `eps_p >= 0`.
/// The trait is object-safe, but the models are generic over it (static dispatch).
///
/// A user curve needs only `yield_stress` and `slope`; the return then uses the
/// safeguarded Newton [`newton_return`]. Voce saturation hardening
/// `sigma_y = s_inf - (s_inf - s0) exp(-eps_p / eps_c)`:
///
/// ```
/// use mca_core::material::IsotropicElastic;
/// use mca_core::math::{Sym3, D3};
/// use mca_core::response::ResponseFunction;
/// use mca_models::plastic::{Hardening, PlasticState, VonMisesWilkins};
///
/// #[derive(Debug)]
/// struct Voce { s0: f64, s_inf: f64, eps_c: f64 }
///
/// impl Hardening for Voce {
///     fn yield_stress(&self, e: f64) -> f64 {
///         self.s_inf - (self.s_inf - self.s0) * (-e / self.eps_c).exp()
///     }
///     fn slope(&self, e: f64) -> f64 {
///         (self.s_inf - self.s0) / self.eps_c * (-e / self.eps_c).exp()
///     }
/// }
///
/// let al = IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap();
/// let voce = Voce { s0: 200e6, s_inf: 300e6, eps_c: 0.02 };
/// let model = VonMisesWilkins::single(al, voce).unwrap();
/// let mut state = PlasticState::default();
/// let trial = Sym3::new(400e6, 0.0, 0.0, 0.0, 0.0, 0.0); // uniaxial, s_tr = 400 MPa
/// let m = ResponseFunction::<D3>::return_factor(&model, 0, &trial, &mut state, 1e-7);
/// // (6.1): s_tr - 3 G d = sigma_y(d), and M s_tr = sigma_y(d).
/// let three_g = 3.0 * al.shear();
/// let sy = model.material(0).hardening.yield_stress(state.eps_p);
/// assert!((400e6 - three_g * state.eps_p - sy).abs() <= 1e-10 * 200e6);
/// assert!((m * 400e6 - sy).abs() < 1e-6);
/// ```
pub trait Hardening: core::fmt::Debug + Send + Sync {
    /// Yield stress `sigma_y(eps_p)`, Pa, at equivalent plastic strain `eps_p >= 0`.
    fn yield_stress(&self, eps_p: Real) -> Real;

    /// Plastic modulus `H(eps_p) = d sigma_y / d eps_p`, Pa (right derivative at kinks;
    /// may be `+inf`, e.g. Ludwik with `n < 1` at `eps_p = 0`).
    fn slope(&self, eps_p: Real) -> Real;

    /// Initial yield stress `sigma_y0 = sigma_y(0)`, Pa.
    #[inline]
    fn initial(&self) -> Real {
        self.yield_stress(0.0)
    }

    /// Solves the radial-return equation (6.1)
    /// `s_trial - three_g d = sigma_y(eps_p + d)` for the plastic-strain increment
    /// `d >= 0`, given the trial von Mises intensity `s_trial` (Pa), the start-of-step
    /// equivalent plastic strain `eps_p` and `three_g = 3 G` (Pa).
    ///
    /// Precondition: `s_trial > sigma_y(eps_p)`. The default is the safeguarded Newton
    /// iteration [`newton_return`]; curves with a closed form override it.
    #[inline]
    fn plastic_increment(&self, eps_p: Real, s_trial: Real, three_g: Real) -> Real {
        newton_return(self, eps_p, s_trial, three_g)
    }
}

/// Safeguarded Newton solution of (6.1) for any non-softening [`Hardening`].
///
/// `d_{k+1} = d_k + g(d_k) / (3G + H(eps_p + d_k))`, `g(d) = s_trial - 3G d - sigma_y(eps_p + d)`,
/// from `d_0 = 0` (monotone from below for concave curves). The root is bracketed by
/// `[0, f / 3G]` with `f = s_trial - sigma_y(eps_p) > 0` (since `sigma_y` does not
/// decrease, `g(f / 3G) <= 0`); a Newton step that leaves the bracket or makes no progress
/// (infinite slope) is replaced by bisection. Stops at `|g| <= 1e-10 sigma_y0`
/// ([`RETURN_TOL`]) or after [`RETURN_MAX_ITER`] iterations, returning the last iterate.
/// Returns 0 when `f <= 0`.
pub fn newton_return<H: Hardening + ?Sized>(
    h: &H,
    eps_p: Real,
    s_trial: Real,
    three_g: Real,
) -> Real {
    let tol = RETURN_TOL * h.initial();
    let g = |d: Real| s_trial - three_g * d - h.yield_stress(eps_p + d);
    let mut d = 0.0;
    let mut gd = g(0.0);
    if gd.is_nan() || gd <= tol {
        return 0.0;
    }
    let (mut lo, mut hi) = (0.0, gd / three_g);
    for _ in 0..RETURN_MAX_ITER {
        let next = d + gd / (three_g + h.slope(eps_p + d));
        d = if next.is_finite() && next != d && next >= lo && next <= hi {
            next
        } else {
            0.5 * (lo + hi)
        };
        gd = g(d);
        if gd.abs() <= tol {
            break;
        }
        if gd > 0.0 {
            lo = d;
        } else {
            hi = d;
        }
    }
    d
}

fn invalid(what: &str, why: String) -> Error {
    Error::Invalid {
        what: what.into(),
        why,
    }
}

fn check_initial(what: &str, sigma_y0: Real) -> Result<()> {
    if sigma_y0.is_finite() && sigma_y0 > 0.0 {
        Ok(())
    } else {
        Err(invalid(
            what,
            format!("initial yield stress sigma_y0 = {sigma_y0} Pa; it must be finite and > 0"),
        ))
    }
}

/// Perfect plasticity: `sigma_y(eps_p) = sigma_y0`, `H = 0`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PerfectlyPlastic {
    sigma_y0: Real,
}

impl PerfectlyPlastic {
    /// From the yield stress `sigma_y0` (Pa, finite and `> 0`).
    pub fn new(sigma_y0: Real) -> Result<Self> {
        check_initial("perfectly plastic yield stress", sigma_y0)?;
        Ok(PerfectlyPlastic { sigma_y0 })
    }
}

impl Hardening for PerfectlyPlastic {
    #[inline]
    fn yield_stress(&self, _eps_p: Real) -> Real {
        self.sigma_y0
    }
    #[inline]
    fn slope(&self, _eps_p: Real) -> Real {
        0.0
    }
    /// Closed form `d = f / 3G`.
    #[inline]
    fn plastic_increment(&self, eps_p: Real, s_trial: Real, three_g: Real) -> Real {
        ((s_trial - self.yield_stress(eps_p)) / three_g).max(0.0)
    }
}

/// A linear-hardening slope together with its kind: the same "10 GPa" means three
/// different materials (formulation 6.1, 6.3, 12.5 and open question Q15).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HardeningSlope {
    /// Plastic modulus `H = d sigma_y / d eps_p`, Pa.
    Plastic(Real),
    /// Uniaxial tangent modulus `E_t = d sigma / d eps` after yield, Pa (`0 <= E_t < E`);
    /// `H = E E_t / (E - E_t)`.
    Tangent(Real),
    /// The seed code's hardening modulus `E_h`, slope of the intensity against the total
    /// equivalent strain `sum d sigma_int^tr / 3G`, Pa (`0 <= E_h < 3G`);
    /// `H = 3 G E_h / (3G - E_h)`.
    SeedEh(Real),
}

impl HardeningSlope {
    /// The plastic modulus `H` (Pa) this slope means for a material of Young's modulus
    /// `E` and shear modulus `G`: `H`, `E E_t / (E - E_t)` or `3 G E_h / (3G - E_h)`.
    /// Refuses negative or non-finite values, `E_t >= E` and `E_h >= 3G` (they would need
    /// an infinite or negative `H`).
    pub fn plastic_modulus(&self, material: &IsotropicElastic) -> Result<Real> {
        let what = "hardening slope";
        let (e, three_g) = (material.young, 3.0 * material.shear());
        let (name, v) = match *self {
            HardeningSlope::Plastic(v) => ("plastic modulus H", v),
            HardeningSlope::Tangent(v) => ("tangent modulus E_t", v),
            HardeningSlope::SeedEh(v) => ("seed hardening modulus E_h", v),
        };
        if !(v.is_finite() && v >= 0.0) {
            return Err(invalid(
                what,
                format!("{name} = {v} Pa; it must be finite and >= 0 (softening is not supported)"),
            ));
        }
        match *self {
            HardeningSlope::Plastic(h) => Ok(h),
            HardeningSlope::Tangent(et) if et < e => Ok(e * et / (e - et)),
            HardeningSlope::Tangent(et) => Err(invalid(
                what,
                format!(
                    "tangent modulus E_t = {et} Pa must be < E = {e} Pa \
                     (H = E E_t / (E - E_t) would be infinite or negative)"
                ),
            )),
            HardeningSlope::SeedEh(eh) if eh < three_g => Ok(three_g * eh / (three_g - eh)),
            HardeningSlope::SeedEh(eh) => Err(invalid(
                what,
                format!(
                    "seed hardening modulus E_h = {eh} Pa must be < 3G = {three_g} Pa \
                     (H = 3G E_h / (3G - E_h) would be infinite or negative)"
                ),
            )),
        }
    }
}

/// Linear isotropic hardening `sigma_y(eps_p) = sigma_y0 + H eps_p` (formulation 6.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearHardening {
    sigma_y0: Real,
    h: Real,
}

impl LinearHardening {
    /// From the initial yield stress `sigma_y0` (Pa) and a slope of a stated kind,
    /// converted to the plastic modulus with the material's `E` and `G`
    /// ([`HardeningSlope::plastic_modulus`]).
    pub fn new(sigma_y0: Real, slope: HardeningSlope, material: &IsotropicElastic) -> Result<Self> {
        Self::with_plastic_modulus(sigma_y0, slope.plastic_modulus(material)?)
    }

    /// From `sigma_y0` (Pa, `> 0`) and the plastic modulus `H` (Pa, `>= 0`).
    pub fn with_plastic_modulus(sigma_y0: Real, h: Real) -> Result<Self> {
        check_initial("linear hardening", sigma_y0)?;
        if !(h.is_finite() && h >= 0.0) {
            return Err(invalid(
                "linear hardening",
                format!("plastic modulus H = {h} Pa; it must be finite and >= 0"),
            ));
        }
        Ok(LinearHardening { sigma_y0, h })
    }

    /// Plastic modulus `H`, Pa.
    pub fn plastic_modulus(&self) -> Real {
        self.h
    }

    /// Uniaxial tangent modulus `E_t = E H / (E + H)`, Pa, for Young's modulus `E` (Pa).
    pub fn tangent_modulus(&self, young: Real) -> Real {
        young * self.h / (young + self.h)
    }
}

impl Hardening for LinearHardening {
    #[inline]
    fn yield_stress(&self, eps_p: Real) -> Real {
        self.sigma_y0 + self.h * eps_p
    }
    #[inline]
    fn slope(&self, _eps_p: Real) -> Real {
        self.h
    }
    #[inline]
    fn initial(&self) -> Real {
        self.sigma_y0
    }
    /// Closed form `d = f / (3G + H)`, `f = s_trial - sigma_y(eps_p)`.
    #[inline]
    fn plastic_increment(&self, eps_p: Real, s_trial: Real, three_g: Real) -> Real {
        ((s_trial - self.yield_stress(eps_p)) / (three_g + self.h)).max(0.0)
    }
}

/// Power-law hardening `sigma_y(eps_p) = s0 + K (eps0 + eps_p)^n`, Pa.
///
/// Ludwik: `eps0 = 0`, `sigma_y = s0 + K eps_p^n` (slope infinite at 0 for `n < 1`);
/// Swift: `s0 = 0`, `sigma_y = K (eps0 + eps_p)^n`. Slope `H = K n (eps0 + eps_p)^(n-1)`.
/// The return uses the safeguarded Newton [`newton_return`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerLaw {
    s0: Real,
    k: Real,
    eps0: Real,
    n: Real,
}

impl PowerLaw {
    /// General form `s0 + K (eps0 + eps_p)^n`: `s0 >= 0`, `K >= 0` (Pa), `eps0 >= 0`,
    /// `n >= 0`, all finite, and `sigma_y0 = s0 + K eps0^n > 0` (with `n > 0` when
    /// `eps0 = 0`, so that the curve is continuous at 0).
    pub fn new(s0: Real, k: Real, eps0: Real, n: Real) -> Result<Self> {
        let what = "power-law hardening";
        for (name, v) in [("s0", s0), ("K", k), ("eps0", eps0), ("n", n)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(
                    what,
                    format!("{name} = {v}; it must be finite and >= 0"),
                ));
            }
        }
        if eps0 == 0.0 && n == 0.0 && k > 0.0 {
            return Err(invalid(
                what,
                "n = 0 with eps0 = 0 is a jump at eps_p = 0; use perfect plasticity".into(),
            ));
        }
        let p = PowerLaw { s0, k, eps0, n };
        check_initial(what, p.yield_stress(0.0))?;
        Ok(p)
    }

    /// Ludwik `sigma_y = s0 + K eps_p^n` (`s0 > 0`, `K >= 0` in Pa; `n > 0`).
    pub fn ludwik(s0: Real, k: Real, n: Real) -> Result<Self> {
        Self::new(s0, k, 0.0, n)
    }

    /// Swift `sigma_y = K (eps0 + eps_p)^n` (`K > 0` in Pa; `eps0 > 0`; `n >= 0`).
    pub fn swift(k: Real, eps0: Real, n: Real) -> Result<Self> {
        Self::new(0.0, k, eps0, n)
    }

    /// Parameters `(s0, K, eps0, n)`.
    pub fn parameters(&self) -> (Real, Real, Real, Real) {
        (self.s0, self.k, self.eps0, self.n)
    }
}

impl Hardening for PowerLaw {
    #[inline]
    fn yield_stress(&self, eps_p: Real) -> Real {
        let x = self.eps0 + eps_p.max(0.0);
        if x == 0.0 {
            self.s0
        } else {
            self.s0 + self.k * x.powf(self.n)
        }
    }
    #[inline]
    fn slope(&self, eps_p: Real) -> Real {
        let x = self.eps0 + eps_p.max(0.0);
        if self.n == 0.0 || self.k == 0.0 {
            0.0
        } else if x == 0.0 {
            match self.n.partial_cmp(&1.0) {
                Some(core::cmp::Ordering::Less) => Real::INFINITY,
                Some(core::cmp::Ordering::Equal) => self.k,
                _ => 0.0,
            }
        } else {
            self.k * self.n * x.powf(self.n - 1.0)
        }
    }
}

/// Any built-in hardening curve, dispatched by `match` (no `dyn`): lets one
/// monomorphised model, e.g. `VonMisesWilkins<AnyHardening>`, serve a scene whose
/// materials use different built-in curves.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyHardening {
    /// [`PerfectlyPlastic`].
    Perfect(PerfectlyPlastic),
    /// [`LinearHardening`].
    Linear(LinearHardening),
    /// [`PowerLaw`].
    PowerLaw(PowerLaw),
    /// [`Tabulated`].
    Tabulated(Tabulated),
}

macro_rules! any_dispatch {
    ($self:ident, $h:ident => $e:expr) => {
        match $self {
            AnyHardening::Perfect($h) => $e,
            AnyHardening::Linear($h) => $e,
            AnyHardening::PowerLaw($h) => $e,
            AnyHardening::Tabulated($h) => $e,
        }
    };
}

impl Hardening for AnyHardening {
    #[inline]
    fn yield_stress(&self, eps_p: Real) -> Real {
        any_dispatch!(self, h => h.yield_stress(eps_p))
    }
    #[inline]
    fn slope(&self, eps_p: Real) -> Real {
        any_dispatch!(self, h => h.slope(eps_p))
    }
    #[inline]
    fn initial(&self) -> Real {
        any_dispatch!(self, h => h.initial())
    }
    #[inline]
    fn plastic_increment(&self, eps_p: Real, s_trial: Real, three_g: Real) -> Real {
        any_dispatch!(self, h => h.plastic_increment(eps_p, s_trial, three_g))
    }
}

impl From<PerfectlyPlastic> for AnyHardening {
    fn from(h: PerfectlyPlastic) -> Self {
        AnyHardening::Perfect(h)
    }
}
impl From<LinearHardening> for AnyHardening {
    fn from(h: LinearHardening) -> Self {
        AnyHardening::Linear(h)
    }
}
impl From<PowerLaw> for AnyHardening {
    fn from(h: PowerLaw) -> Self {
        AnyHardening::PowerLaw(h)
    }
}
impl From<Tabulated> for AnyHardening {
    fn from(h: Tabulated) -> Self {
        AnyHardening::Tabulated(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plastic::point::{aluminium, uniaxial_stress_path};
    use proptest::prelude::*;

    fn rel(a: Real, b: Real) -> Real {
        (a - b).abs() / b.abs().max(1e-300)
    }

    #[test]
    fn slope_kinds_convert_per_formulation() {
        let al = aluminium();
        let h = HardeningSlope::Plastic(10e9).plastic_modulus(&al).unwrap();
        assert_eq!(h, 10e9);
        let h_t = HardeningSlope::Tangent(10e9).plastic_modulus(&al).unwrap();
        assert!(rel(h_t, 70e9 * 10e9 / 60e9) < 1e-14);
        assert!((h_t / 1e9 - 11.667).abs() < 5e-4, "{h_t}");
        let h_e = HardeningSlope::SeedEh(10e9).plastic_modulus(&al).unwrap();
        assert!((h_e / 1e9 - 11.413).abs() < 5e-4, "{h_e}");
        let lin = LinearHardening::new(200e6, HardeningSlope::SeedEh(10e9), &al).unwrap();
        assert!((lin.tangent_modulus(70e9) / 1e9 - 9.813).abs() < 5e-4);
        let lin = LinearHardening::new(200e6, HardeningSlope::Plastic(10e9), &al).unwrap();
        assert!(rel(lin.tangent_modulus(70e9), 8.75e9) < 1e-14);
    }

    #[test]
    fn slope_kinds_refuse_impossible_values() {
        let al = aluminium();
        for s in [
            HardeningSlope::Plastic(-1.0),
            HardeningSlope::Tangent(-1.0),
            HardeningSlope::SeedEh(-1.0),
            HardeningSlope::Plastic(Real::NAN),
            HardeningSlope::Tangent(70e9),
            HardeningSlope::Tangent(80e9),
            HardeningSlope::SeedEh(3.0 * al.shear()),
            HardeningSlope::SeedEh(100e9),
        ] {
            let e = s.plastic_modulus(&al).unwrap_err().to_string();
            assert!(e.contains("hardening slope"), "{s:?}: {e}");
        }
        let e = HardeningSlope::Tangent(70e9)
            .plastic_modulus(&al)
            .unwrap_err();
        assert!(e.to_string().contains("must be < E"), "{e}");
        let e = HardeningSlope::SeedEh(90e9)
            .plastic_modulus(&al)
            .unwrap_err();
        assert!(e.to_string().contains("must be < 3G"), "{e}");
        assert!(LinearHardening::with_plastic_modulus(0.0, 1e9).is_err());
        assert!(LinearHardening::with_plastic_modulus(200e6, -1e9).is_err());
        assert!(PerfectlyPlastic::new(-5.0).is_err());
        assert!(PerfectlyPlastic::new(Real::INFINITY).is_err());
    }

    /// Formulation 12.5: the three readings of "10 GPa" at 1 % uniaxial strain.
    #[test]
    fn uniaxial_one_percent_for_each_slope_kind() {
        let al = aluminium();
        for (slope, sigma, eps_p) in [
            (HardeningSlope::Plastic(10e9), 262.50e6, 6.25e-3),
            (HardeningSlope::Tangent(10e9), 271.43e6, 6.1224e-3),
            (HardeningSlope::SeedEh(10e9), 270.09e6, 6.1415e-3),
        ] {
            let lin = LinearHardening::new(200e6, slope, &al).unwrap();
            let out = uniaxial_stress_path(al, lin, &[(0.01, 400)]);
            let last = out.last().unwrap();
            eprintln!(
                "{slope:?}: sigma(1%) = {:.4} MPa, eps_p = {:.6e}",
                last.sigma / 1e6,
                last.eps_p
            );
            assert!(
                (last.sigma - sigma).abs() < 0.006e6,
                "{slope:?}: {}",
                last.sigma
            );
            assert!(rel(last.eps_p, eps_p) < 1e-4, "{slope:?}: {}", last.eps_p);
            // residual strain at zero stress equals eps_p for uniaxial stress
            assert!((last.strain - last.sigma / al.young - last.eps_p).abs() < 1e-9);
        }
    }

    #[test]
    fn power_laws() {
        let l = PowerLaw::ludwik(200e6, 500e6, 0.5).unwrap();
        assert_eq!(l.initial(), 200e6);
        assert!(rel(l.yield_stress(0.04), 300e6) < 1e-14);
        assert!(rel(l.slope(0.04), 500e6 * 0.5 / 0.2) < 1e-14);
        assert_eq!(l.slope(0.0), Real::INFINITY);
        let s = PowerLaw::swift(500e6, 0.01, 0.2).unwrap();
        assert!(rel(s.initial(), 500e6 * 0.01f64.powf(0.2)) < 1e-14);
        assert!(rel(s.yield_stress(0.09), 500e6 * 0.1f64.powf(0.2)) < 1e-14);
        assert!(rel(s.slope(0.09), 500e6 * 0.2 * 0.1f64.powf(-0.8)) < 1e-14);
        assert!(PowerLaw::swift(500e6, 0.0, 0.2).is_err(), "sigma_y0 = 0");
        assert!(PowerLaw::ludwik(200e6, 500e6, -0.5).is_err());
        assert!(PowerLaw::ludwik(200e6, -5.0, 0.5).is_err());
        assert!(PowerLaw::ludwik(200e6, 5.0, 0.0).is_err());
        assert!(PowerLaw::new(1e6, 1e6, Real::NAN, 1.0).is_err());
        // n = 1 Ludwik is linear hardening.
        let lin = PowerLaw::ludwik(200e6, 10e9, 1.0).unwrap();
        let al = aluminium();
        let out = uniaxial_stress_path(al, lin, &[(0.01, 100)]);
        assert!((out.last().unwrap().sigma - 262.5e6).abs() < 1.0);
    }

    #[test]
    fn newton_handles_infinite_initial_slope() {
        let l = PowerLaw::ludwik(200e6, 500e6, 0.3).unwrap();
        let three_g = 3.0 * aluminium().shear();
        let s_tr = 260e6;
        let d = l.plastic_increment(0.0, s_tr, three_g);
        let g = s_tr - three_g * d - l.yield_stress(d);
        assert!(d > 0.0 && g.abs() <= 1e-10 * 200e6, "d = {d}, g = {g}");
    }

    #[test]
    fn any_hardening_dispatches() {
        let al = aluminium();
        let lin = LinearHardening::new(200e6, HardeningSlope::Plastic(10e9), &al).unwrap();
        let a = AnyHardening::from(lin);
        assert_eq!(a.yield_stress(0.01), lin.yield_stress(0.01));
        assert_eq!(a.slope(0.01), 10e9);
        assert_eq!(a.initial(), 200e6);
        let p = AnyHardening::from(PerfectlyPlastic::new(100e6).unwrap());
        assert_eq!(p.plastic_increment(0.3, 100e6 + 3.0, 3.0), 1.0);
        let t = AnyHardening::from(Tabulated::new(vec![(0.0, 1.0), (1.0, 2.0)]).unwrap());
        assert_eq!(t.yield_stress(0.5), 1.5);
        let w = AnyHardening::from(PowerLaw::swift(1.0, 1.0, 1.0).unwrap());
        assert_eq!(w.yield_stress(1.0), 2.0);
    }

    fn any_curve(kind: u8) -> AnyHardening {
        match kind % 5 {
            0 => PerfectlyPlastic::new(200e6).unwrap().into(),
            1 => LinearHardening::with_plastic_modulus(200e6, 10e9)
                .unwrap()
                .into(),
            2 => PowerLaw::ludwik(200e6, 400e6, 0.35).unwrap().into(),
            3 => PowerLaw::swift(600e6, 0.004, 0.18).unwrap().into(),
            _ => Tabulated::new(vec![
                (0.0, 200e6),
                (0.002, 240e6),
                (0.01, 250e6),
                (0.05, 330e6),
                (0.2, 331e6),
            ])
            .unwrap()
            .into(),
        }
    }

    proptest! {
        /// Every built-in solve of (6.1) satisfies the equation to 1e-10 sigma_y0, agrees
        /// with the generic Newton, and gives d >= 0 with M in (0, 1].
        #[test]
        fn return_equation_is_solved(
            kind in 0u8..5,
            eps_n in 0.0..0.3f64,
            excess in 1e-6..5.0f64,
        ) {
            let h = any_curve(kind);
            let three_g = 3.0 * aluminium().shear();
            let sy_n = h.yield_stress(eps_n);
            let s_tr = sy_n * (1.0 + excess);
            let d = h.plastic_increment(eps_n, s_tr, three_g);
            let g = s_tr - three_g * d - h.yield_stress(eps_n + d);
            prop_assert!(d >= 0.0);
            prop_assert!(g.abs() <= 1e-10 * h.initial() * 1.0001, "g = {g}");
            let dn = newton_return(&h, eps_n, s_tr, three_g);
            prop_assert!(((dn - d) * three_g).abs() <= 2e-10 * h.initial());
            let m = h.yield_stress(eps_n + d) / s_tr;
            prop_assert!(m > 0.0 && m <= 1.0);
        }
    }
}
