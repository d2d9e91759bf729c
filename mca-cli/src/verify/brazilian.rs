//! The Brazilian (splitting) test: a brittle disc squeezed across a diameter between two
//! driven flats splits along the loaded diameter, where the load sets up a near-uniform
//! tension across it.
//!
//! Two opposite radial forces `F` (per thickness `t`) on the rim of a disc of diameter
//! `D`, at the polar angle `theta` from the loaded diameter, set up at the centre the
//! tension `2 F / (pi D t)` across their line and `-6 F / (pi D t)` along it, so a
//! horizontal stress `2 F / (pi D t) (1 - 4 sin^2 theta)`. The flats spread the load
//! over a few automata: with the vertical force `F_k` that flat automaton `k` at angle
//! `theta_k` applies (radial: `F_k / cos theta_k`), the centre tension is
//! `2 P / (pi D t) h`, `P = sum F_k`, `h = sum F_k (1 - 4 sin^2 theta_k) / cos theta_k / P`
//! (`flat_factor`). For a uniform radial pressure over the arc `2 alpha` this is Hondros'
//! `(sin 2 alpha - alpha) / sin alpha` (`hondros_factor`, reported, with
//! `sin alpha = b / R`); the driven flat is rigid and loads its edges more, so its
//! factor is lower (0.94 against 0.96 at `b / R = 0.17`).
//!
//! With a maximum normal stress criterion the disc first breaks when the centre tension
//! reaches the tensile strength `sigma_t`; the crack then runs along the diameter at
//! about the same load, so the peak force gives `sigma_t` too. Both are compared with
//! `sigma_t` (5 %), with the flat factor of their step.
//!
//! The flats are the automata within `0.15 R` of the loaded diameter in the outermost
//! automaton size of each pole, driven together; `b` is their largest distance from
//! the diameter plus half an automaton size (the width each carries). The caps within
//! 2.5 automaton sizes of the poles do not break: a loaded edge of a lattice
//! concentrates stress at its corners, as at the grips of the bars of
//! [`super::fracture`]. 2D hexagonal lattice, plane stress; reported besides: where the
//! first pair broke (distance from the centre over `R`) and the share of the broken
//! pairs within `R / 4` of the loaded diameter.

use super::CaseResult;
use crate::build::build;
use crate::registry::breakable_mask;
use crate::runner;
use crate::scene::Scene;
use anyhow::{anyhow, bail, Result};
use mca_core::math::{Dim, Real, D2};
use mca_core::solver::pair_state;
use mca_models::fracture::{Breakable, MaxNormalStress};
use mca_models::LinearElastic;

/// Automaton size, m.
const D: f64 = 1e-3;
const E: f64 = 70e9;
const NU: f64 = 0.3;
/// Tensile strength of the maximum normal stress criterion, Pa.
const STRENGTH: f64 = 50e6;
/// Half-width of the flats over the disc radius (before rounding to the lattice).
const FLAT: f64 = 0.15;
/// Depth of the unbreakable caps, automaton sizes.
const CAP: f64 = 2.5;
/// Speed of each flat, m/s (v / c_P about 2e-5: quasi-static).
const SPEED: f64 = 0.1;

/// The Brazilian disc case.
pub struct Case {
    /// Case name.
    pub name: &'static str,
    /// Disc diameter, automaton sizes.
    diameter: usize,
}

/// The case: a disc 40 automata across (1449 automata), also in the quick suite.
///
/// The load at the first break is deterministic, but the peak comes after a sequence of
/// breaks whose order a round-off perturbation can change. On a disc 24 across (518
/// automata) flat speeds changed by 1e-14 to 3e-12 of themselves moved the peak's
/// centre tension from 1.0 % to 10.2 % above the strength (eight runs; the first break
/// stayed at 0.085 %), so a 5 % check of it passed or failed by chance. At 40 across
/// the same perturbations gave 2.2 % to 3.3 %.
pub fn cases() -> Vec<Case> {
    vec![Case {
        name: "brazilian-disc-maxnormal-hex-ps",
        diameter: 40,
    }]
}

/// Hondros' centre-tension factor of a uniform radial pressure over a flat of
/// half-width `b` on a disc of radius `r`, for the vertical resultant:
/// `(sin 2 alpha - alpha) / sin alpha`, `sin alpha = b / r`.
pub fn hondros_factor(b: Real, r: Real) -> Real {
    let alpha = (b / r).asin();
    ((2.0 * alpha).sin() - alpha) / alpha.sin()
}

/// Centre-tension factor of vertical point forces `f` (N) at polar angles from the
/// loaded diameter with sines `sin` (radial forces on the rim, module note).
fn flat_factor(f: &[Real], sin: &[Real]) -> Real {
    let total: Real = f.iter().sum();
    let weighted: Real = f
        .iter()
        .zip(sin)
        .map(|(f, s)| f * (1.0 - 4.0 * s * s) / (1.0 - s * s).sqrt())
        .sum();
    weighted / total
}

impl Case {
    fn radius(&self) -> f64 {
        0.5 * self.diameter as f64 * D
    }

    /// The scene text of the case.
    pub fn scene(&self) -> String {
        let r = self.radius();
        let b = FLAT * r;
        // The flats approach by about 4.5 sigma_t / E D when the disc splits (measured
        // at D = 40 automata): run to twice that (the case stops once it has split).
        let duration = 9.0 * STRENGTH / E * 2.0 * r / (2.0 * SPEED);
        let ramp = 0.05 * duration;
        let flat = |lo: f64, hi: f64| {
            format!(
                "{{ type = \"box\", lo = [{:e}, {lo:e}], hi = [{:e}, {hi:e}] }}",
                r - b,
                r + b
            )
        };
        let drive =
            |v: f64| format!("[0.0, [[0.0, 0.0], [{ramp:e}, {v:e}], [{duration:e}, {v:e}]]]");
        format!(
            "[scene]\nname = \"{}\"\ndimension = 2\nmode = \"plane-stress\"\n\n\
             [[material]]\nname = \"rock\"\nyoung = {E:e}\npoisson = {NU}\ndensity = 2700.0\n\n\
             [[material]]\nname = \"cap\"\nyoung = {E:e}\npoisson = {NU}\ndensity = 2700.0\n\n\
             [lattice]\nkind = \"hex\"\nspacing = {D:e}\n\n\
             [specimen]\nshape = {{ type = \"ball\", centre = [{r:e}, {r:e}], radius = {r:e} }}\n\n\
             [[region]]\nmaterial = \"cap\"\nshape = {{ type = \"union\", shapes = [\
             {{ type = \"half-space\", point = [0.0, {:e}], normal = [0.0, 1.0] }}, \
             {{ type = \"half-space\", point = [0.0, {:e}], normal = [0.0, -1.0] }}] }}\n\n\
             [[group]]\nname = \"bottom\"\nshape = {}\n\n\
             [[group]]\nname = \"top\"\nshape = {}\n\n\
             [[boundary]]\ngroup = \"bottom\"\nvelocity = {}\n\n\
             [[boundary]]\ngroup = \"top\"\nvelocity = {}\n\n\
             [fracture]\ncriterion = {{ kind = \"max-normal-stress\", tensile_strength = {STRENGTH:e} }}\n\
             materials = [\"rock\"]\n\n\
             [run]\nduration = {duration:e}\ndamping = {{ local = 0.3 }}\n\n[output]\nevery = 20\n",
            self.name,
            CAP * D,
            2.0 * r - CAP * D,
            flat(-D, D),
            flat(2.0 * r - D, 2.0 * r + D),
            drive(SPEED),
            drive(-SPEED),
        )
    }

    /// Runs the case and compares with the Hondros centre tension.
    pub fn run(&self) -> Result<Vec<CaseResult>> {
        let scene = super::case_scene(self.name, &self.scene())?;
        let start = std::time::Instant::now();
        let out = split(&scene, self.radius())?;
        let wall = start.elapsed().as_secs_f64();
        let row = |quantity: &str, expected: f64, measured: f64, tol: Option<f64>| {
            CaseResult::new(
                self.name,
                "2d-plane-stress",
                "hex",
                quantity,
                expected,
                measured,
                tol,
                out.automata,
                wall,
            )
        };
        Ok(vec![
            row("centre_tension_at_peak", STRENGTH, out.peak, Some(0.05)),
            row(
                "centre_tension_at_first_break",
                STRENGTH,
                out.first,
                Some(0.05),
            ),
            // Reported: 1 for a point load.
            row("hondros_factor", 1.0, out.hondros, None),
            row("flat_factor", 1.0, out.factor, None),
            // Reported: 0 at the centre; 1 at the rim.
            row("first_break_radius_ratio", 1.0, out.first_radius, None),
            // Reported: 1 when every broken pair lies on the split.
            row("split_share", 1.0, out.split_share, None),
        ])
    }
}

struct Outcome {
    /// Centre tension at the peak force, Pa.
    peak: Real,
    /// Centre tension one step before the first pair broke, Pa.
    first: Real,
    /// Hondros factor of the flats' width.
    hondros: Real,
    /// Flat factor at the peak.
    factor: Real,
    /// Distance of the first broken pair's midpoint from the centre over `R`.
    first_radius: Real,
    /// Share of the broken pairs whose midpoints lie within `R / 4` of the loaded
    /// diameter.
    split_share: Real,
    automata: usize,
}

fn split(scene: &Scene, r: Real) -> Result<Outcome> {
    let b = build::<D2>(scene)?;
    let mask = match &scene.fracture {
        Some(f) => breakable_mask(f, &b.material_names)?,
        None => bail!("no [fracture]"),
    };
    let criterion = Breakable::new(MaxNormalStress::new(STRENGTH)?, mask);
    let mut s = runner::solver(&b, LinearElastic::new(b.materials.clone())?, criterion)?;
    let top = s
        .velocity_bcs
        .iter()
        .position(|bc| bc.name == "top")
        .ok_or_else(|| anyhow!("no boundary on the top group"))?;
    let members: Vec<usize> = b
        .groups
        .iter()
        .find(|g| g.name == "top")
        .ok_or_else(|| anyhow!("no top group"))?
        .members
        .iter()
        .map(|&a| a as usize)
        .collect();
    let x = |a: usize| D2::component(&b.packing.positions[a], 0) - r;
    let half_width =
        members.iter().map(|&a| x(a).abs()).fold(0.0, Real::max) + 0.5 * b.packing.spacing;
    let sin: Vec<Real> = members
        .iter()
        .map(|&a| {
            let y = D2::component(&b.packing.positions[a], 1) - r;
            x(a) / x(a).hypot(y)
        })
        .collect();
    let mut f = vec![0.0; members.len()];
    let per_force = 1.0 / (std::f64::consts::PI * r * b.packing.thickness);
    let mut peak: Real = 0.0;
    let mut factor = Real::NAN;
    let mut first = Real::NAN;
    let mut first_radius = Real::NAN;
    let mut prev: Real = 0.0;
    for _ in 0..b.steps {
        s.advance()?;
        // The vertical force of each flat automaton on the disc: its pair force.
        for (fk, &a) in f.iter_mut().zip(&members) {
            *fk = D2::component(&s.automata.force[a], 1);
        }
        let h = flat_factor(&f, &sin);
        let tension = D2::component(&s.reactions[top], 1).abs() * per_force * h;
        if tension > peak {
            peak = tension;
            factor = h;
        }
        if s.broken_pairs() > 0 {
            if first.is_nan() {
                first = prev;
                first_radius = broken_midpoints(&s.pairs.state, &s.pairs.ij, &s.automata.pos)
                    .map(|m| ((m[0] - r).powi(2) + (m[1] - r).powi(2)).sqrt() / r)
                    .fold(Real::INFINITY, Real::min);
            }
            if tension < 0.5 * peak {
                break;
            }
        }
        prev = tension;
    }
    s.check_finite()?;
    if first.is_nan() {
        bail!("no pair broke (peak centre tension {peak:.4e} Pa)");
    }
    let mids: Vec<[Real; 2]> =
        broken_midpoints(&s.pairs.state, &s.pairs.ij, &s.automata.pos).collect();
    let on_split = mids.iter().filter(|m| (m[0] - r).abs() <= 0.25 * r).count();
    Ok(Outcome {
        peak,
        first,
        hondros: hondros_factor(half_width, r),
        factor,
        first_radius,
        split_share: on_split as Real / mids.len() as Real,
        automata: b.packing.len(),
    })
}

/// Midpoints of the pairs that are not linked, m.
fn broken_midpoints<'a>(
    state: &'a [u8],
    ij: &'a [[u32; 2]],
    pos: &'a [<D2 as Dim>::Vector],
) -> impl Iterator<Item = [Real; 2]> + 'a {
    state
        .iter()
        .zip(ij)
        .filter(|(st, _)| **st != pair_state::LINKED)
        .map(move |(_, &[i, j])| {
            let m = (pos[i as usize] + pos[j as usize]) * 0.5;
            [D2::component(&m, 0), D2::component(&m, 1)]
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A uniform radial pressure over the arc, in many point forces, gives Hondros'
    /// factor; a point load gives 1.
    #[test]
    fn flat_factor_of_a_uniform_pressure_is_hondros() {
        let (r, b) = (1.0, 0.25);
        let alpha = (b / r as Real).asin();
        let n = 20_000;
        let (mut f, mut sin) = (Vec::new(), Vec::new());
        for k in 0..n {
            let theta = -alpha + (k as Real + 0.5) / n as Real * 2.0 * alpha;
            f.push(theta.cos());
            sin.push(theta.sin());
        }
        let (h, exact) = (flat_factor(&f, &sin), hondros_factor(b, r));
        assert!((h - exact).abs() < 1e-8, "{h} against {exact}");
        assert!((exact - 0.92577).abs() < 1e-5, "{exact}");
        assert_eq!(flat_factor(&[3.0], &[0.0]), 1.0);
    }
}
