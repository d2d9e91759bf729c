//! A circular hole in a wide plate under uniaxial tension, against Kirsch's solution: 2D
//! hexagonal in plane stress, solved by the static solver, without and with the surface
//! correction (`docs/surface-correction.md`).
//!
//! The plate is `W = 30 a` wide and `2 W` long, with a hole of radius `a = 8 d` at its
//! centre (132,729 automata). Its ends are pulled apart along `y` and free along `x`
//! (one automaton of the bottom end is held along `x`). At `2 a / W = 1/15` the finite
//! width raises the stress at the hole by about 0.5 % over the infinite plate's
//! (Heywood's fit of Howland's solution, `K_t = (2 + (1 - 2a/W)^3) / (1 - 2a/W)` = 3.014
//! on the gross section), less along the ligament. The far-field stress `S` is the end
//! reaction over the section. The stress `sigma_yy` of the automata on the ligament
//! (the row through the hole's centre, across the load), the third and the fifth from
//! the hole (centres at about `1.3 a` and `1.55 a`), is compared with Kirsch's at their
//! centres: `sigma_rr = S/2 (1 - a^2/r^2) + S/2 (1 - 4 a^2/r^2 + 3 a^4/r^4) cos 2t`,
//! `sigma_tt = S/2 (1 + a^2/r^2) - S/2 (1 + 3 a^4/r^4) cos 2t`,
//! `sigma_rt = -S/2 (1 + 2 a^2/r^2 - 3 a^4/r^4) sin 2t`, with `t` the angle from the load.
//! The automaton next to the hole is left out: its cell spans the steepest gradient and
//! the jagged rim of the lattice.
//!
//! Without the correction the rim is the compliant surface layer of the lattice and
//! sheds stress to the ligament, which reads 2.4e-2 and 3.8e-2 high, reported only. With
//! it the rows are checked at 2 % (measured 1.4e-2 low and 1.6e-2 high). On a coarser
//! hole, `a = 5 d` in a plate `40 a` wide, the corrected rows read 3.3e-2 low and
//! 3.0e-2 high, the uncorrected 3.1e-2 and 5.9e-2 high.

use super::{CaseResult, ALU_DENSITY as RHO, ALU_POISSON as NU, ALU_YOUNG as E, SPACING as D};
use anyhow::{anyhow, Result};
use mca_core::math::{Real, D2};

/// Hole radius over the spacing.
const RADIUS: f64 = 8.0;
/// Plate width over the hole radius.
const WIDTH: f64 = 30.0;
/// End speed, m/s, and the run's duration, s.
const V: f64 = 1e-3;
const T: f64 = 1e-4;
/// Tolerance of the ligament rows with the surface correction.
const TOL: f64 = 0.02;
/// The ligament automata compared: the `k`-th automaton out from the hole (0 is next to
/// it) of the row through the centre.
const ROWS: [usize; 2] = [2, 4];

/// One plate.
#[derive(Clone, Debug)]
pub struct Case {
    /// Name, `hole-hex-ps[-surface]`.
    pub name: String,
    /// `[specimen] surface_correction`.
    surface: bool,
}

/// The plate without and with the surface correction.
pub fn cases() -> Vec<Case> {
    [false, true]
        .into_iter()
        .map(|surface| Case {
            name: format!("hole-hex-ps{}", if surface { "-surface" } else { "" }),
            surface,
        })
        .collect()
}

/// Kirsch's `sigma_yy / S` at `(x, y)` from the centre of a hole of radius `a` in an
/// infinite plate under the far-field stress `S` along `y`.
pub fn kirsch_yy(x: Real, y: Real, a: Real) -> Real {
    let r2 = x * x + y * y;
    let (q2, q4) = (a * a / r2, (a * a / r2).powi(2));
    // The angle from the load axis: cos t = y / r, sin t = x / r.
    let (c2, s2) = ((y * y - x * x) / r2, 2.0 * x * y / r2);
    let srr = 0.5 * (1.0 - q2) + 0.5 * (1.0 - 4.0 * q2 + 3.0 * q4) * c2;
    let stt = 0.5 * (1.0 + q2) - 0.5 * (1.0 + 3.0 * q4) * c2;
    let srt = -0.5 * (1.0 + 2.0 * q2 - 3.0 * q4) * s2;
    let (cos2, sin2) = (y * y / r2, x * x / r2);
    srr * cos2 + stt * sin2 - srt * s2
}

impl Case {
    /// The plate's centre, m.
    fn centre() -> [f64; 2] {
        let w = WIDTH * RADIUS * D;
        [0.5 * w, w]
    }

    /// The scene text.
    pub fn scene(&self) -> String {
        let (a, w) = (RADIUS * D, WIDTH * RADIUS * D);
        let [cx, cy] = Self::centre();
        let mut groups = String::new();
        for k in ROWS {
            // One automaton of the row nearest the centre's height (rows are 0.87 d
            // apart), between `a + k d` and `a + (k + 1) d` from the centre.
            let lo = [cx + a + k as f64 * D, cy - 0.45 * D];
            let hi = [lo[0] + D, cy + 0.45 * D];
            groups += &format!(
                "[[group]]\nname = \"lig{k}\"\nshape = {{ type = \"box\", lo = [{:e}, {:e}], hi = [{:e}, {:e}] }}\n\n\
                 [[measure]]\nkind = \"group-stress\"\nname = \"lig{k}\"\ngroup = \"lig{k}\"\ncomponent = \"yy\"\n\n",
                lo[0], lo[1], hi[0], hi[1]
            );
        }
        format!(
            "[scene]\nname = \"{}\"\ndimension = 2\nmode = \"plane-stress\"\n\n\
             [[material]]\nname = \"al\"\nyoung = {E:e}\npoisson = {NU}\ndensity = {RHO}\n\n\
             [lattice]\nkind = \"hex\"\nspacing = {D:e}\n\n\
             [specimen]\nsurface_correction = {}\n\n\
             [specimen.shape]\ntype = \"difference\"\n\
             base = {{ type = \"box\", lo = [0.0, 0.0], hi = [{w:e}, {:e}] }}\n\
             minus = {{ type = \"ball\", centre = [{cx:e}, {cy:e}], radius = {a:e} }}\n\n\
             [[group]]\nname = \"bottom\"\nside = \"y-min\"\n\n\
             [[group]]\nname = \"top\"\nside = \"y-max\"\n\n\
             [[group]]\nname = \"pin\"\nshape = {{ type = \"box\", lo = [{:e}, -1.0], hi = [{:e}, {:e}] }}\n\n\
             {groups}\
             [[boundary]]\ngroup = \"bottom\"\nvelocity = [\"free\", 0.0]\n\n\
             [[boundary]]\ngroup = \"pin\"\nvelocity = [0.0, 0.0]\n\n\
             [[boundary]]\ngroup = \"top\"\nvelocity = [\"free\", {V:e}]\n\n\
             [[measure]]\nkind = \"stress\"\nname = \"far\"\ngroup = \"top\"\naxis = \"y\"\n\n\
             [run]\nsolver = \"static\"\nduration = {T:e}\nload_steps = 1\n",
            self.name,
            self.surface,
            2.0 * w,
            cx - 0.5 * D,
            cx + 0.5 * D,
            0.6 * D,
        )
    }

    /// Solves the plate and compares the ligament's stresses with Kirsch's.
    pub fn run(&self) -> Result<Vec<CaseResult>> {
        let scene = super::case_scene(&self.name, &self.scene())?;
        let start = std::time::Instant::now();
        let (built, report) = super::elastic::run_case::<D2>(&scene)?;
        let last = |name: &str| super::last_value(&report, &self.name, name);
        let far = last("far")?;
        let [cx, cy] = Self::centre();
        let a = RADIUS * D;
        let wall = start.elapsed().as_secs_f64();
        let mut out = Vec::new();
        for k in ROWS {
            let name = format!("lig{k}");
            let group = built
                .groups
                .iter()
                .find(|g| g.name == name)
                .ok_or_else(|| anyhow!("case {}: no group {name}", self.name))?;
            let p = &built.packing.positions;
            let expected = group
                .members
                .iter()
                .map(|&i| {
                    let x = p[i as usize];
                    kirsch_yy(x[0] - cx, x[1] - cy, a)
                })
                .sum::<Real>()
                / group.members.len() as Real;
            let tol = self.surface.then_some(TOL);
            let mut row = CaseResult::new(
                &self.name,
                "2d-plane-stress",
                "hex",
                "ligament_stress",
                expected,
                last(&name)? / far,
                tol,
                built.packing.len(),
                wall,
            );
            row.solver = "static".into();
            out.push(row);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::kirsch_yy;

    #[test]
    fn kirsch_gives_three_across_the_rim_none_along_it_and_one_far_away() {
        let a = 2.0;
        assert!((kirsch_yy(a, 0.0, a) - 3.0).abs() < 1e-12);
        // On the load axis at the rim, sigma_yy is the radial stress of a free rim.
        assert!(kirsch_yy(0.0, a, a).abs() < 1e-12);
        assert!((kirsch_yy(1e4, 3e4, a) - 1.0).abs() < 1e-6);
        // The ligament: 1 + a^2 / (2 r^2) + 3 a^4 / (2 r^4).
        let r = 1.5 * a;
        let lig = 1.0 + 0.5 / 2.25 + 1.5 / 2.25f64.powi(2);
        assert!((kirsch_yy(r, 0.0, a) - lig).abs() < 1e-12);
    }
}
