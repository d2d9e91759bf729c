//! Cantilever bending: a beam clamped at one end and pushed sideways at the other, solved
//! by the static solver, against Timoshenko's beam: 3D SC, FCC and HCP, and 2D square and
//! hexagonal in plane stress.
//!
//! The beam is `5 h` long with a square `h x h` section in 3D (`h` in lattice spacings,
//! the nearest-neighbour distance: 8 layers of SC at `h = 8`, 11 of FCC, 9 by 10 of HCP)
//! and `h` deep in 2D (of the scene's thickness), its axis along `x`. The root layer
//! (`x-min`, one layer of centres) is held in every component and rotation; the tip
//! layer (`x-max`) is moved by `u` along `y`, free along `x` and `z`, so the end section
//! may turn (a tip held over two layers would also hold its slope
//! and stiffen the beam). The tip reaction `F` over `u` is the stiffness, against
//! `k = 1 / (L^3 / (3 E I) + L / (kappa G A))` with `L` the distance between the root
//! and tip centres, `I = b h^3 / 12` and `A = b h` of the section whose extents are the
//! number of layers of centres times their spacing (`build::layer_height`, the
//! convention of the `stress` measure's default area), and Cowper's
//! `kappa = 10 (1 + nu) / (12 + 11 nu)`.
//!
//! Unlike the tension cases, whose constants come from an interior gauge section, this
//! is a specimen-level quantity in a stress field that varies across the section, so the
//! surface layer of automata weighs in (the outer fibres carry the bending). On SC the
//! free faces miss only the pairs normal to them, and the beam is within 1.1 % of
//! Timoshenko's from `h = 4` (clamped-root effects of the short beam make it slightly
//! stiff). On FCC and HCP the free faces miss oblique pairs that stiffen the surface
//! layer in its plane, so the beam is soft by about `1.5 / h` (FCC) and `0.65 / h`
//! (HCP): first order in the automaton size, as the specimen-level E of the tension
//! cases. The many-body term is not the cause: at `nu = 0`, where it vanishes, FCC at
//! `h = 8` is as soft (0.831 against 0.806 at 0.3). Measured stiffness over Timoshenko's
//! at h = 4, 8, 12, 16: FCC 0.601, 0.806, 0.875, 0.905; HCP (h = 4, 8, 16) 0.690, 0.914, 0.960; SC (4, 8, 16) 0.989,
//! 1.004, 1.009. In 2D the same: square 0.995 and 1.000 at h = 8 and 16, hexagonal
//! 0.813 and 0.919 (0.847 at `nu = 0`, 0.799 at 0.45, h = 8). So SC and square are
//! checked against the beam (2 %); FCC, HCP and hexagonal are reported.

use super::{CaseResult, ALU_DENSITY as RHO, ALU_POISSON as NU, ALU_YOUNG as E, SPACING as D};
use crate::build::{layer_height, SceneDim};
use crate::scene::Scene;
use anyhow::Result;
use mca_core::math::{Real, D2, D3};

/// Beam length over its depth.
const SLENDERNESS: usize = 5;
/// Tip speed, m/s, and the run's duration, s: the tip moves `u = V T` (0.5 um).
const V: f64 = 1e-3;
const T: f64 = 5e-4;
/// Tolerance on SC and square.
const TOL: f64 = 0.02;

/// One cantilever.
#[derive(Clone, Debug)]
pub struct Case {
    /// Name, `bending-<lattice>[-ps]-h<h>`.
    pub name: String,
    /// 2 (plane stress) or 3.
    dim: u8,
    lattice: &'static str,
    /// Section side, lattice spacings.
    h: usize,
    tol: Option<f64>,
    /// `[specimen] surface_correction`.
    surface: bool,
}

/// The cantilevers: every lattice at `h = 8`; the full suite adds 16.
pub fn cases(quick: bool) -> Vec<Case> {
    let sizes: &[usize] = if quick { &[8] } else { &[8, 16] };
    let mut v = Vec::new();
    for &h in sizes {
        for (dim, lattice, checked) in [
            (3, "sc", true),
            (3, "fcc", false),
            (3, "hcp", false),
            (2, "square", true),
            (2, "hex", false),
        ] {
            let mode = if dim == 2 { "-ps" } else { "" };
            v.push(Case {
                name: format!("bending-{lattice}{mode}-h{h}"),
                dim,
                lattice,
                h,
                tol: checked.then_some(TOL),
                surface: false,
            });
            // With the surface correction (`docs/surface-correction.md`); it leaves
            // SC and square faces as they are.
            if checked {
                continue;
            }
            v.push(Case {
                name: format!("bending-{lattice}{mode}-h{h}-surface"),
                dim,
                lattice,
                h,
                tol: None,
                surface: true,
            });
        }
    }
    v
}

impl Case {
    /// The scene text.
    pub fn scene(&self) -> String {
        let (l, h) = ((SLENDERNESS * self.h) as f64 * D, self.h as f64 * D);
        let (dim, mode, hi, fixed, tip) = if self.dim == 2 {
            (
                2,
                "mode = \"plane-stress\"\n",
                format!("{l:e}, {h:e}"),
                "0.0, 0.0".to_string(),
                format!("\"free\", {V:e}"),
            )
        } else {
            (
                3,
                "",
                format!("{l:e}, {h:e}, {h:e}"),
                "0.0, 0.0, 0.0".to_string(),
                format!("\"free\", {V:e}, \"free\""),
            )
        };
        let lo = vec!["0.0"; dim].join(", ");
        format!(
            "[scene]\nname = \"{}\"\ndimension = {dim}\n{mode}\n\
             [[material]]\nname = \"al\"\nyoung = {E:e}\npoisson = {NU}\ndensity = {RHO}\n\n\
             [lattice]\nkind = \"{}\"\nspacing = {D:e}\n\n\
             [specimen]\nshape = {{ type = \"box\", lo = [{lo}], hi = [{hi}] }}\n\
             surface_correction = {}\n\n\
             [[group]]\nname = \"root\"\nside = \"x-min\"\nlayers = 0.2\n\n\
             [[group]]\nname = \"tip\"\nside = \"x-max\"\nlayers = 0.2\n\n\
             [[boundary]]\ngroup = \"root\"\nvelocity = [{fixed}]\nfix_rotation = true\n\n\
             [[boundary]]\ngroup = \"tip\"\nvelocity = [{tip}]\n\n\
             [run]\nsolver = \"static\"\nduration = {T:e}\nload_steps = 1\n",
            self.name, self.lattice, self.surface
        )
    }

    /// Solves the beam and compares its stiffness with Timoshenko's.
    pub fn run(&self) -> Result<Vec<CaseResult>> {
        let scene = super::case_scene(&self.name, &self.scene())?;
        if self.dim == 2 {
            self.measure::<D2>(&scene)
        } else {
            self.measure::<D3>(&scene)
        }
    }

    fn measure<Dm: SceneDim>(&self, scene: &Scene) -> Result<Vec<CaseResult>> {
        let start = std::time::Instant::now();
        let (built, report) = super::elastic::run_case::<Dm>(scene)?;
        let last = |name: &str| super::last_value(&report, &self.name, name);
        let (force, time) = (last("reaction_tip_y")?, last("time")?);
        let u = V * time;
        let p = &built.packing;
        let x = p.positions.iter().map(|x| Dm::component(x, 0));
        let length =
            x.clone().fold(Real::NEG_INFINITY, Real::max) - x.fold(Real::INFINITY, Real::min);
        let depth = layer_height(p, 1);
        let width = if self.dim == 2 {
            p.thickness
        } else {
            layer_height(p, 2)
        };
        let (inertia, area) = (width * depth.powi(3) / 12.0, width * depth);
        let g = E / (2.0 * (1.0 + NU));
        let kappa = 10.0 * (1.0 + NU) / (12.0 + 11.0 * NU);
        let compliance = length.powi(3) / (3.0 * E * inertia) + length / (kappa * g * area);
        let dimension = super::dimension_name((self.dim == 2).then_some("plane-stress"));
        let mut row = CaseResult::new(
            &self.name,
            &dimension,
            self.lattice,
            "bending_stiffness",
            1.0 / compliance,
            force / u,
            self.tol,
            built.packing.len(),
            start.elapsed().as_secs_f64(),
        );
        row.solver = "static".into();
        Ok(vec![row])
    }
}
