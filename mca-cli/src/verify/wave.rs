//! Wave speeds (formulation 12.4): the long-wavelength P and S speeds of every lattice,
//! in 3D, plane strain and plane stress, measured with the explicit solver.
//!
//! The block starts undeformed with a velocity pulse `v(x) = v0 exp(-(x - x0)^2 / (2 s^2))`
//! along `x` (P) or `y` (S), the same across the block. It splits into two pulses that run
//! apart (d'Alembert: `v = (f(x - c t) + f(x + c t)) / 2`). The speed comes from the
//! second moment of the velocity over a core about the block's axis,
//! `M(t) = sum w (x - x0)^2 v / sum w v` (reference coordinates; `w` a smooth bump of
//! the distance from the axis, which keeps the weight per length along `x` even where
//! the lattice is turned obliquely: with a sharp-edged prism the oblique speeds came out
//! up to 7e-3 off, against 1e-5 with the bump): in the continuum
//! `M(t) = M(0) + c^2 t^2`. The same holds on the lattice with `c` the long-wavelength
//! speed: with `V(k, t)` the lattice sum `sum v_n exp(i k x_n)`, an acoustic branch
//! `V(k, t) = V(k, 0) cos(w(k) t)`, and `M` is `-V''(0, t) / V(0, t)`, which only sees
//! `w^2 = c^2 k^2 + O(k^4)`. So the measurement carries no dispersion error of the
//! pulse width, and `c` is the square root of the slope of a straight line fitted to
//! `M` against `t^2`.
//!
//! What the block's faces do is kept out of the core: the lateral faces release their
//! stress from the first step on, and the release runs inwards at the P speed, so the
//! run stops when it has covered the distance from the faces to the core less two
//! spacings (also for S waves: run on until their own pulse has covered that distance,
//! the S speeds come out 3-12 % off); the ends lie five pulse widths beyond the pulses
//! by then. Measured (with a sharp-edged core of half-width 2): the speeds do not move
//! with the pulse width (1.5 to 3.5 spacings: S speeds to the last digit printed, P
//! speeds by 3e-5 at most).

use super::plastic::fit;
use super::CaseResult;
use crate::build::{build, SceneDim};
use crate::runner;
use crate::scene::Scene;
use anyhow::{anyhow, bail, Result};
use mca_core::math::{VectorSpace, D2, D3};
use mca_core::switching::Never;
use mca_models::LinearElastic;

const E: f64 = 70e9;
const NU: f64 = 0.3;
const RHO: f64 = 2700.0;
/// Lattice spacing, m.
const D: f64 = 1e-3;
/// Pulse width `s`, spacings.
const WIDTH: f64 = 2.5;
/// Radius of the core about the block's axis, spacings.
const CORE: f64 = 4.0;
/// Pulse amplitude over the wave speed (the strain of the pulse).
const AMPLITUDE: f64 = 1e-6;
/// Tolerance on the speeds (formulation 12.4 expects at most 2 % dispersion error of a
/// time of flight; this measurement has none, and every lattice is within 6.2e-4).
const TOL: f64 = 0.005;

/// Which wave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wave {
    /// Longitudinal: velocity along the propagation (`x`).
    P,
    /// Transverse: velocity along `y`.
    S,
}

/// One wave in one lattice and stress mode.
#[derive(Clone, Debug)]
pub struct Case {
    /// Name.
    pub name: String,
    dim: u8,
    /// `plane-strain`, `plane-stress` or none (3D).
    mode: Option<&'static str>,
    lattice: &'static str,
    /// Lattice orientation (`[lattice] orientation`, degrees; empty: the lattice axes
    /// along the block's).
    orientation: &'static [f64],
    wave: Wave,
    /// Half-width of the block across the propagation, spacings.
    half_width: f64,
}

/// The cases (the same sizes quick or not: the runs are short): every lattice with its
/// axes along the block's, in every stress mode, and each lattice turned obliquely to
/// the propagation (plane strain in 2D), which an anisotropic lattice would not pass.
pub fn cases(_quick: bool) -> Vec<Case> {
    const OBLIQUE_3D: &[f64] = &[30.0, 20.0, 10.0];
    const OBLIQUE_2D: &[f64] = &[30.0];
    let mut v = Vec::new();
    let mut push = |dim, mode, lattice, orientation: &'static [f64]| {
        for wave in [Wave::P, Wave::S] {
            let w = match wave {
                Wave::P => "p",
                Wave::S => "s",
            };
            let suffix = super::mode_suffix(mode);
            let turned = if orientation.is_empty() {
                ""
            } else {
                "-oblique"
            };
            v.push(Case {
                name: format!("wave-{w}-{lattice}{suffix}{turned}"),
                dim,
                mode,
                lattice,
                orientation,
                wave,
                half_width: if dim == 3 { 14.0 } else { 24.0 },
            });
        }
    };
    for lattice in ["fcc", "hcp", "sc"] {
        push(3, None, lattice, &[]);
    }
    for mode in ["plane-strain", "plane-stress"] {
        for lattice in ["hex", "square"] {
            push(2, Some(mode), lattice, &[]);
        }
    }
    for lattice in ["fcc", "hcp", "sc"] {
        push(3, None, lattice, OBLIQUE_3D);
    }
    for lattice in ["hex", "square"] {
        push(2, Some("plane-strain"), lattice, OBLIQUE_2D);
    }
    v
}

impl Case {
    /// `3d`, `2d-plane-strain` or `2d-plane-stress`.
    fn dimension(&self) -> String {
        super::dimension_name(self.mode)
    }

    /// The continuum speed of formulation 12.4, m/s.
    pub fn expected(&self) -> f64 {
        let g = E / (2.0 * (1.0 + NU));
        match (self.wave, self.mode) {
            (Wave::S, _) => (g / RHO).sqrt(),
            // The plate's P speed.
            (Wave::P, Some("plane-stress")) => (E / ((1.0 - NU * NU) * RHO)).sqrt(),
            (Wave::P, _) => {
                let lambda = E * NU / ((1.0 + NU) * (1.0 - 2.0 * NU));
                ((lambda + 2.0 * g) / RHO).sqrt()
            }
        }
    }

    /// The P speed of the case's stress mode (how fast the faces' release runs in), m/s.
    fn release_speed(&self) -> f64 {
        Case {
            wave: Wave::P,
            ..self.clone()
        }
        .expected()
    }

    /// Distance the release covers before the run stops, spacings.
    fn reach(&self) -> f64 {
        self.half_width - CORE - 2.0
    }

    /// Block extent `[x, y, z]`, spacings: five widths of pulse beyond the distance a
    /// pulse runs at the P speed (at three, the tails that reach the ends move the P
    /// speeds by 1e-4).
    fn extent(&self) -> [f64; 3] {
        let along = 2.0 * (self.reach() + 5.0 * WIDTH);
        [along, 2.0 * self.half_width, 2.0 * self.half_width]
    }

    /// Scene text: a free block of aluminium at rest (the pulse is set on the solver).
    pub fn scene(&self) -> String {
        let dim = self.dim as usize;
        let ext = self.extent();
        let hi: Vec<String> = (0..dim).map(|k| format!("{:e}", ext[k] * D)).collect();
        let lo = vec!["0.0"; dim].join(", ");
        let mode = self
            .mode
            .map(|m| format!("mode = \"{m}\"\n"))
            .unwrap_or_default();
        format!(
            "[scene]\nname = \"{}\"\ndimension = {dim}\n{mode}\n\
             [[material]]\nname = \"al\"\nyoung = {E:e}\npoisson = {NU}\ndensity = {RHO}\n\n\
             [lattice]\nkind = \"{}\"\nspacing = {D:e}\norientation = [{}]\n\n\
             [specimen]\nshape = {{ type = \"box\", lo = [{lo}], hi = [{}] }}\n\n\
             [run]\nsteps = 1\n",
            self.name,
            self.lattice,
            self.orientation
                .iter()
                .map(|a| format!("{a:?}"))
                .collect::<Vec<_>>()
                .join(", "),
            hi.join(", ")
        )
    }

    /// Runs the case.
    pub fn run(&self) -> Result<Vec<CaseResult>> {
        let scene = super::case_scene(&self.name, &self.scene())?;
        let row = if self.dim == 2 {
            self.measure::<D2>(&scene)?
        } else {
            self.measure::<D3>(&scene)?
        };
        Ok(vec![row])
    }

    /// Runs the pulse and measures the speed.
    fn measure<Dm: SceneDim>(&self, scene: &Scene) -> Result<CaseResult> {
        let start = std::time::Instant::now();
        let b = build::<Dm>(scene)?;
        let model = LinearElastic::new(b.materials.clone())?;
        let mut s = runner::solver(&b, model, Never)?;
        let n = s.automata.owned;
        let ext = self.extent();
        let x0 = 0.5 * ext[0] * D;
        let axis: Vec<f64> = (1..self.dim as usize).map(|k| 0.5 * ext[k] * D).collect();
        let component = match self.wave {
            Wave::P => 0,
            Wave::S => 1,
        };
        let c = self.expected();
        let v0 = AMPLITUDE * c;
        // The core: automata within `CORE` spacings of the axis, each weighted by a
        // smooth bump of its distance `r` from it, `cos^2(pi r / (2 CORE d))`, so that
        // the weight per length along `x` stays even where the lattice is oblique to
        // the block (a sharp cut lets it jump as sites cross the prism's edge).
        let core: Vec<(usize, f64)> = (0..n)
            .filter_map(|i| {
                let p = s.automata.ref_pos[i];
                let r = axis
                    .iter()
                    .enumerate()
                    .map(|(k, a)| (p.get(k + 1) - a).powi(2))
                    .sum::<f64>()
                    .sqrt()
                    / (CORE * D);
                (r < 1.0).then(|| (i, (0.5 * std::f64::consts::PI * r).cos().powi(2)))
            })
            .collect();
        if core.is_empty() {
            bail!("case {}: no automaton in the core", self.name);
        }
        for i in 0..n {
            let x = s.automata.ref_pos[i].get(0) - x0;
            let v = v0 * (-0.5 * (x / (WIDTH * D)).powi(2)).exp();
            s.automata.vel[i].set(component, v);
        }
        let moment = |s: &mca_core::solver::Solver<Dm, LinearElastic>| {
            let (mut m0, mut m2) = (0.0, 0.0);
            for &(i, weight) in &core {
                let x = s.automata.ref_pos[i].get(0) - x0;
                let v = weight * s.automata.vel[i].get(component);
                m0 += v;
                m2 += x * x * v;
            }
            m2 / m0
        };
        let t_end = self.reach() * D / self.release_speed();
        let steps = (t_end / b.config.dt).floor() as u64;
        if steps < 10 {
            bail!(
                "case {}: only {steps} steps before the release arrives",
                self.name
            );
        }
        let mut samples = vec![(0.0, moment(&s))];
        for _ in 0..steps {
            s.advance()
                .map_err(|e| anyhow!("case {}: {e}", self.name))?;
            samples.push((s.time * s.time, moment(&s)));
        }
        // A pulse that does not spread (or a slope that is not a number) reads as speed 0,
        // which fails the comparison.
        let measured = fit(&samples).0.max(0.0).sqrt();
        let quantity = match self.wave {
            Wave::P => "p_wave_speed",
            Wave::S => "s_wave_speed",
        };
        let wall = start.elapsed().as_secs_f64();
        Ok(CaseResult::new(
            &self.name,
            &self.dimension(),
            self.lattice,
            quantity,
            c,
            measured,
            Some(TOL),
            n,
            wall,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expected_speeds_are_those_of_formulation_12_4() {
        let speed = |name: &str| {
            cases(true)
                .into_iter()
                .find(|c| c.name == name)
                .unwrap()
                .expected()
        };
        for (name, value) in [
            ("wave-p-fcc", 5907.6),
            ("wave-s-fcc", 3157.8),
            ("wave-p-hex-pe", 5907.6),
            ("wave-p-hex-ps", 5337.6),
            ("wave-s-hex-ps", 3157.8),
        ] {
            assert!((speed(name) - value).abs() < 0.1, "{name}: {}", speed(name));
        }
    }

    #[test]
    fn the_fit_recovers_a_line() {
        let pts: Vec<(f64, f64)> = (0..20).map(|k| (k as f64, 3.0 + 2.5 * k as f64)).collect();
        assert!((fit(&pts).0 - 2.5).abs() < 1e-12);
    }
}
