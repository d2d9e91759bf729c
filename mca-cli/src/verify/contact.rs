//! Contact verification with rigid bodies (formulation 9.1 and the rigid contact law of
//! `mca_core::solver::rigid`), each case a scene with `[[body]]` tables:
//!
//! - `sliding-rigid-plate-square-ps`: an elastic block pressed on a rigid plate by a
//!   constant force `N`, then dragged sideways at its top. The plate's tangential
//!   reaction peaks at `mu_s N` when the block starts to slide and settles at `mu_k N`
//!   while it slides (5 % each).
//! - `platen-compression-square-ps`: a block between two frictionless platens, the top
//!   one moved down and held. Young's modulus from an interior gauge (two rows two
//!   automata inside each platen) is compared with `E` (1 %); the apparent modulus from
//!   the platen travel is reported: the contact force does not enter the surface
//!   automata's pivot, a boundary layer of order `r0 / H` (1.4 % at 10 rows).
//! - `hertz-sphere-sc`: a rigid sphere (`R = 10 r0`) pressed `0.2 r0` into a simple
//!   cubic block on a held base, against `F = 4/3 E* R^(1/2) delta^(3/2)`. The
//!   load-depth exponent between `delta = 0.1 r0` and `0.2 r0` is compared with 3/2
//!   (10 %; a linear contact spring gives 1). The force ratio to Hertz is reported: the
//!   contact is only 1.4 automata wide at the final depth, and the block 5.7 contact
//!   radii deep on a held base, stiffer than a half-space by about 10 %.

use super::CaseResult;
use crate::build::{build, SceneDim};
use crate::runner;
use crate::scene::Scene;
use anyhow::{bail, Result};
use mca_core::math::{Dim, Real, D2, D3};
use mca_core::solver::Solver;
use mca_core::switching::Never;
use mca_models::LinearElastic;

/// Automaton size, m.
const D: f64 = 1e-3;
const E: f64 = 70e9;
const NU: f64 = 0.3;

/// A contact case.
pub struct Case {
    /// Case name.
    pub name: &'static str,
    kind: Kind,
}

#[derive(Clone, Copy)]
enum Kind {
    Sliding,
    Platen,
    Hertz,
}

/// The cases (all small enough for the quick suite).
pub fn cases(_quick: bool) -> Vec<Case> {
    vec![
        Case {
            name: "sliding-rigid-plate-square-ps",
            kind: Kind::Sliding,
        },
        Case {
            name: "platen-compression-square-ps",
            kind: Kind::Platen,
        },
        Case {
            name: "hertz-sphere-sc",
            kind: Kind::Hertz,
        },
    ]
}

const MU_S: f64 = 0.5;
const MU_K: f64 = 0.4;
/// Pressing force of the sliding case, N (per metre of depth in 2D).
const PRESS: f64 = 2e4;
/// Rows of the platen block.
const PLATEN_ROWS: usize = 10;
/// Sphere radius of the Hertz case, m.
const SPHERE: f64 = 10.0 * D;

fn material(dim: usize) -> String {
    let mode = if dim == 2 {
        "mode = \"plane-stress\"\n"
    } else {
        ""
    };
    format!(
        "dimension = {dim}\n{mode}\n[[material]]\nname = \"al\"\nyoung = {E:e}\npoisson = {NU}\ndensity = 2700.0\n\n"
    )
}

impl Case {
    /// The scene text of the case.
    pub fn scene(&self) -> String {
        let head = format!("[scene]\nname = \"{}\"\n", self.name);
        match self.kind {
            Kind::Sliding => {
                let (t1, t2, ramp, vx) = (5e-5, 1e-4, 1e-5, 0.02);
                format!(
                    "{head}{}[lattice]\nkind = \"square\"\nspacing = {D:e}\n\n\
                     [specimen]\nshape = {{ type = \"box\", lo = [0.0, 0.0], hi = [{:e}, {:e}] }}\n\n\
                     [[group]]\nname = \"top\"\nside = \"y-max\"\nlayers = 0.75\n\n\
                     [[group]]\nname = \"bottom\"\nside = \"y-min\"\nlayers = 0.75\n\n\
                     [[load]]\ngroup = \"top\"\nforce = [\"free\", [[0.0, 0.0], [{t1:e}, {:e}]]]\n\n\
                     [[boundary]]\ngroup = \"top\"\nvelocity = [[[0.0, 0.0], [{t2:e}, 0.0], [{:e}, {vx:e}]], \"free\"]\nfix_rotation = true\n\n\
                     [[body]]\nname = \"plate\"\nshape = \"plane\"\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n\
                     friction = {{ static_coefficient = {MU_S}, kinetic_coefficient = {MU_K} }}\n\n\
                     [run]\nduration = {:e}\ndamping = {{ local = 0.3 }}\n\n[output]\nevery = 100\n",
                    material(2),
                    4.0 * D,
                    2.0 * D,
                    -PRESS,
                    t2 + ramp,
                    t2 + 4e-4
                )
            }
            Kind::Platen => {
                let (v, tr) = (0.01, 2e-5);
                let t1 = 1e-5 * PLATEN_ROWS as f64;
                let h = PLATEN_ROWS as f64 * D;
                let row = |k: usize| {
                    format!(
                        "{{ type = \"box\", lo = [0.0, {:e}], hi = [{:e}, {:e}] }}",
                        k as f64 * D,
                        6.0 * D,
                        (k + 1) as f64 * D
                    )
                };
                format!(
                    "{head}{}[lattice]\nkind = \"square\"\nspacing = {D:e}\n\n\
                     [specimen]\nshape = {{ type = \"box\", lo = [0.0, 0.0], hi = [{:e}, {h:e}] }}\n\n\
                     [[group]]\nname = \"gauge_lo\"\nshape = {}\n\n\
                     [[group]]\nname = \"gauge_hi\"\nshape = {}\n\n\
                     [[body]]\nname = \"bottom\"\nshape = \"plane\"\npoint = [0.0, 0.0]\nnormal = [0.0, 1.0]\n\n\
                     [[body]]\nname = \"top\"\nshape = \"plane\"\npoint = [0.0, {h:e}]\nnormal = [0.0, -1.0]\n\
                     velocity = [0.0, [[0.0, 0.0], [{tr:e}, {:e}], [{t1:e}, {:e}], [{:e}, 0.0]]]\n\n\
                     [run]\nduration = {:e}\ndamping = {{ local = 0.3 }}\n\n[output]\nevery = 100\n",
                    material(2),
                    6.0 * D,
                    row(2),
                    row(PLATEN_ROWS - 3),
                    -v,
                    -v,
                    t1 + tr,
                    t1 + tr + 3e-5 * PLATEN_ROWS as f64
                )
            }
            Kind::Hertz => {
                let (v, t_load) = (2.0, 1e-4);
                // Touching the top face (contact radius r0 / 2 above the top centres),
                // between the four central automata.
                let cy = 7.5 * D + 0.5 * D + SPHERE;
                format!(
                    "{head}{}[lattice]\nkind = \"sc\"\nspacing = {D:e}\n\n\
                     [specimen]\nshape = {{ type = \"box\", lo = [0.0, 0.0, 0.0], hi = [{:e}, {:e}, {:e}] }}\n\n\
                     [[group]]\nname = \"base\"\nside = \"y-min\"\nlayers = 0.75\n\n\
                     [[boundary]]\ngroup = \"base\"\nvelocity = [0.0, 0.0, 0.0]\n\n\
                     [[body]]\nname = \"ball\"\nshape = \"sphere\"\ncentre = [{:e}, {cy:e}, {:e}]\nradius = {SPHERE:e}\n\
                     velocity = [0.0, [[0.0, 0.0], [5e-6, {:e}], [{t_load:e}, {:e}], [{:e}, 0.0]], 0.0]\n\n\
                     [run]\nduration = {:e}\ndamping = {{ local = 0.3 }}\n\n[output]\nevery = 100\n",
                    material(3),
                    16.0 * D,
                    8.0 * D,
                    16.0 * D,
                    8.0 * D,
                    8.0 * D,
                    -v,
                    -v,
                    t_load + 5e-6,
                    t_load + 3e-5
                )
            }
        }
    }

    /// Runs the case.
    pub fn run(&self) -> Result<Vec<CaseResult>> {
        let scene = super::case_scene(self.name, &self.scene())?;
        let start = std::time::Instant::now();
        let rows = match self.kind {
            Kind::Sliding => sliding(&scene)?,
            Kind::Platen => platen(&scene)?,
            Kind::Hertz => hertz(&scene)?,
        };
        let wall = start.elapsed().as_secs_f64();
        let (dimension, lattice) = match self.kind {
            Kind::Hertz => ("3d", "sc"),
            _ => ("2d-plane-stress", "square"),
        };
        Ok(rows
            .into_iter()
            .map(|r| {
                CaseResult::new(
                    self.name,
                    dimension,
                    lattice,
                    r.quantity,
                    r.expected,
                    r.measured,
                    r.tolerance,
                    r.automata,
                    wall,
                )
            })
            .collect())
    }
}

/// One measured quantity before it is labelled with the case.
struct Row {
    quantity: &'static str,
    expected: f64,
    measured: f64,
    tolerance: Option<f64>,
    automata: usize,
}

type Elastic<Dm> = Solver<Dm, LinearElastic, Never>;

fn solver<Dm: SceneDim>(scene: &Scene) -> Result<(Elastic<Dm>, u64, Vec<Vec<u32>>)> {
    let b = build::<Dm>(scene)?;
    let s = runner::solver(&b, LinearElastic::new(b.materials.clone())?, Never)?;
    let groups = b.groups.iter().map(|g| g.members.clone()).collect();
    Ok((s, b.steps, groups))
}

fn y<Dm: SceneDim>(v: &Dm::Vector) -> Real {
    Dm::component(v, 1)
}

fn sliding(scene: &Scene) -> Result<Vec<Row>> {
    let (mut s, steps, _) = solver::<D2>(scene)?;
    let t2 = 1e-4;
    let (mut peak, mut late, mut count): (Real, Real, u32) = (0.0, 0.0, 0);
    for k in 0..steps {
        s.advance()?;
        let r = s.rigid.bodies[0].reaction;
        let ratio = D2::component(&r, 0).abs() / y::<D2>(&r).abs();
        if s.time > t2 {
            peak = peak.max(ratio);
        }
        if k > 3 * steps / 4 {
            late += ratio;
            count += 1;
        }
    }
    s.check_finite()?;
    let n = s.automata.len();
    let normal = y::<D2>(&s.rigid.bodies[0].reaction).abs();
    let row = |quantity, expected, measured| Row {
        quantity,
        expected,
        measured,
        tolerance: Some(0.05),
        automata: n,
    };
    Ok(vec![
        row("normal_force", PRESS, normal),
        row("static_friction_ratio", MU_S, peak),
        row("kinetic_friction_ratio", MU_K, late / count as Real),
    ])
}

fn platen(scene: &Scene) -> Result<Vec<Row>> {
    let (mut s, steps, groups) = solver::<D2>(scene)?;
    let [lo, hi] = [&groups[0], &groups[1]];
    let gauge0 = y::<D2>(&(s.group_centroid(hi) - s.group_centroid(lo)));
    s.run(steps)?;
    s.check_finite()?;
    let (b, t) = (&s.rigid.bodies[0], &s.rigid.bodies[1]);
    if b.contacts == 0 || t.contacts == 0 {
        bail!("a platen lost contact with the block");
    }
    let stress = y::<D2>(&t.reaction) / (6.0 * D);
    let strain = -y::<D2>(&t.displacement) / (PLATEN_ROWS as f64 * D);
    let gauge = 1.0 - y::<D2>(&(s.group_centroid(hi) - s.group_centroid(lo))) / gauge0;
    let n = s.automata.len();
    Ok(vec![
        Row {
            quantity: "youngs_modulus",
            expected: E,
            measured: stress / gauge,
            tolerance: Some(0.01),
            automata: n,
        },
        Row {
            quantity: "apparent_youngs_modulus",
            expected: E,
            measured: stress / strain,
            tolerance: None,
            automata: n,
        },
        Row {
            quantity: "bottom_platen_force",
            expected: y::<D2>(&t.reaction),
            measured: -y::<D2>(&b.reaction),
            tolerance: Some(1e-3),
            automata: n,
        },
    ])
}

fn hertz(scene: &Scene) -> Result<Vec<Row>> {
    let (mut s, steps, _) = solver::<D3>(scene)?;
    let e_star = E / (1.0 - NU * NU);
    let law = |delta: f64| 4.0 / 3.0 * e_star * SPHERE.sqrt() * delta.powf(1.5);
    let mut samples = Vec::new();
    for k in 0..steps {
        s.advance()?;
        let b = &s.rigid.bodies[0];
        if k % 20 == 0 || k + 1 == steps {
            samples.push((-y::<D3>(&b.displacement), y::<D3>(&b.reaction)));
        }
    }
    s.check_finite()?;
    let window: Vec<(f64, f64)> = samples
        .into_iter()
        .filter(|&(dl, _)| dl >= 0.1 * D)
        .collect();
    let (Some(&lo), Some(&hi)) = (window.first(), window.last()) else {
        bail!("the sphere did not reach 0.1 r0");
    };
    let mean = window.iter().map(|&(dl, f)| f / law(dl)).sum::<f64>() / window.len() as f64;
    let exponent = (hi.1 / lo.1).ln() / (hi.0 / lo.0).ln();
    let n = s.automata.len();
    let row = |quantity, expected, measured, tolerance| Row {
        quantity,
        expected,
        measured,
        tolerance,
        automata: n,
    };
    Ok(vec![
        row("hertz_exponent", 1.5, exponent, Some(0.1)),
        row("hertz_force_ratio", 1.0, mean, None),
    ])
}
