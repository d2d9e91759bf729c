//! Cantilever bending: a 3D beam clamped at one end and pushed sideways at the other,
//! solved by the static solver, against Timoshenko's beam.
//!
//! The beam is `5 h` long with a square `h x h` section (`h` in lattice spacings, the
//! nearest-neighbour distance: 8 layers of SC at `h = 8`, 11 of FCC, 9 by 10 of HCP), its
//! axis along `x`. The root layer (`x-min`, one layer of centres) is held in every component
//! and rotation; the tip layer (`x-max`) is moved by `u` along `y`, free along `x` and
//! `z`, so the end section may turn (a tip held over two layers would also hold its slope
//! and stiffen the beam). The tip reaction `F` over `u` is the stiffness, against
//! `k = 1 / (L^3 / (3 E I) + L / (kappa G A))` with `L` the distance between the root
//! and tip centres, `I = b h^3 / 12` and `A = b h` of the section whose extents are the
//! number of layers of centres times their spacing (the convention of the `stress`
//! measure's default area, exact for prismatic specimens), and Cowper's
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
//! `h = 8` is as soft (0.831 against 0.806 at 0.3). Measured stiffness over Timoshenko's at h = 4, 8, 12, 16: FCC 0.601,
//! 0.806, 0.875, 0.905; HCP (h = 4, 8, 16) 0.690, 0.914, 0.960; SC (4, 8, 16) 0.989,
//! 1.004, 1.009. So SC is checked against the beam (2 %) and FCC and HCP are reported.

use super::CaseResult;
use crate::build::build;
use crate::runner::RunOptions;
use crate::static_run::{self, StaticSettings};
use anyhow::{anyhow, Result};
use mca_core::math::{Dim, Real, D3};

const E: f64 = 70e9;
const NU: f64 = 0.3;
const RHO: f64 = 2700.0;
/// Lattice spacing, m.
const D: f64 = 1e-3;
/// Beam length over its depth.
const SLENDERNESS: usize = 5;
/// Tip speed, m/s, and the run's duration, s: the tip moves `u = V T` (0.5 um).
const V: f64 = 1e-3;
const T: f64 = 5e-4;
/// Tolerance on SC.
const TOL_SC: f64 = 0.02;

/// One cantilever.
#[derive(Clone, Debug)]
pub struct Case {
    /// Name, `bending-<lattice>-h<h>`.
    pub name: String,
    lattice: &'static str,
    /// Section side, lattice spacings.
    h: usize,
    tol: Option<f64>,
}

/// The cantilevers: SC, FCC and HCP at `h = 8`; the full suite adds 16.
pub fn cases(quick: bool) -> Vec<Case> {
    let sizes: &[usize] = if quick { &[8] } else { &[8, 16] };
    let mut v = Vec::new();
    for &h in sizes {
        for lattice in ["sc", "fcc", "hcp"] {
            v.push(Case {
                name: format!("bending-{lattice}-h{h}"),
                lattice,
                h,
                tol: (lattice == "sc").then_some(TOL_SC),
            });
        }
    }
    v
}

/// Number of distinct values of `x` (to a thousandth of a spacing) and the mean gap
/// between them: the layers of centres along one axis.
fn layers(mut x: Vec<Real>) -> (usize, Real) {
    x.sort_by(Real::total_cmp);
    let mut n = 1;
    for w in x.windows(2) {
        if w[1] - w[0] > 1e-3 * D {
            n += 1;
        }
    }
    let span = x.last().copied().unwrap_or(0.0) - x.first().copied().unwrap_or(0.0);
    (n, if n > 1 { span / (n - 1) as Real } else { 0.0 })
}

impl Case {
    /// The scene text.
    pub fn scene(&self) -> String {
        let (l, h) = ((SLENDERNESS * self.h) as f64 * D, self.h as f64 * D);
        format!(
            "[scene]\nname = \"{}\"\ndimension = 3\n\n\
             [[material]]\nname = \"al\"\nyoung = {E:e}\npoisson = {NU}\ndensity = {RHO}\n\n\
             [lattice]\nkind = \"{}\"\nspacing = {D:e}\n\n\
             [specimen]\nshape = {{ type = \"box\", lo = [0.0, 0.0, 0.0], hi = [{l:e}, {h:e}, {h:e}] }}\n\n\
             [[group]]\nname = \"root\"\nside = \"x-min\"\nlayers = 0.2\n\n\
             [[group]]\nname = \"tip\"\nside = \"x-max\"\nlayers = 0.2\n\n\
             [[boundary]]\ngroup = \"root\"\nvelocity = [0.0, 0.0, 0.0]\nfix_rotation = true\n\n\
             [[boundary]]\ngroup = \"tip\"\nvelocity = [\"free\", {V:e}, \"free\"]\n\n\
             [run]\nsolver = \"static\"\nduration = {T:e}\nload_steps = 1\n",
            self.name, self.lattice
        )
    }

    /// Solves the beam and compares its stiffness with Timoshenko's.
    pub fn run(&self) -> Result<Vec<CaseResult>> {
        let start = std::time::Instant::now();
        let scene = super::case_scene(&self.name, &self.scene())?;
        let built = build::<D3>(&scene)?;
        let opts = RunOptions {
            out: None,
            quiet: true,
            log_every: None,
            ..Default::default()
        };
        let settings = StaticSettings::from_run(&scene.run)?;
        let report = static_run::run(&built, &opts, &settings)?;
        let last = |name: &str| -> Result<f64> {
            let k = report
                .series
                .column(name)
                .ok_or_else(|| anyhow!("case {}: no column {name}", self.name))?;
            report
                .series
                .rows
                .last()
                .map(|r| r[k])
                .ok_or_else(|| anyhow!("case {}: no rows", self.name))
        };
        let (force, time) = (last("reaction_tip_y")?, last("time")?);
        let u = V * time;
        let axis = |k: usize| -> Vec<Real> {
            built
                .packing
                .positions
                .iter()
                .map(|p| D3::component(p, k))
                .collect()
        };
        let (nx, dx) = layers(axis(0));
        let (ny, dy) = layers(axis(1));
        let (nz, dz) = layers(axis(2));
        let length = (nx - 1) as f64 * dx;
        let (depth, width) = (ny as f64 * dy, nz as f64 * dz);
        let (inertia, area) = (width * depth.powi(3) / 12.0, width * depth);
        let g = E / (2.0 * (1.0 + NU));
        let kappa = 10.0 * (1.0 + NU) / (12.0 + 11.0 * NU);
        let compliance = length.powi(3) / (3.0 * E * inertia) + length / (kappa * g * area);
        let mut row = CaseResult::new(
            &self.name,
            "3d",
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
