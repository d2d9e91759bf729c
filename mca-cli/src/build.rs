//! From a [`Scene`] to a ready packing, materials, groups and boundary conditions.
//!
//! The only dimension-specific part is [`SceneDim`]: which lattices and modes a
//! dimension accepts.

use crate::scene::*;
use anyhow::{anyhow, bail, Context, Result};
use mca_core::lattice::Lattice;
use mca_core::material::{IsotropicElastic, StressMode};
use mca_core::math::{Dim, Real, VectorSpace, D2, D3};
use mca_core::packing::Packing;
use mca_core::solver::{
    ForceBc, Friction, MeanStressScheme, Profile, RigidBody, RigidShape, SolverConfig, VelocityBc,
};
use mca_lattice::{
    correct_surface, Fcc, Hcp, Hexagonal, Sc, Shape, SpecimenBuilder, Square, SurfaceReport,
};
use mca_models::plastic::{
    AnyHardening, HardeningSlope, LinearHardening, PerfectlyPlastic, PowerLaw, Tabulated,
};

/// What a dimension contributes to building a scene.
pub trait SceneDim: Dim {
    /// The lattice named in the scene.
    fn lattice(cfg: &LatticeConfig) -> Result<Box<dyn Lattice<Self>>>;
    /// The stress mode named in the header.
    fn mode(header: &Header) -> Result<StressMode>;
}

impl SceneDim for D3 {
    fn lattice(cfg: &LatticeConfig) -> Result<Box<dyn Lattice<D3>>> {
        if let Some(t) = cfg.thickness {
            bail!("lattice.thickness = {t} m applies to 2D scenes only; remove it for dimension 3");
        }
        Ok(match cfg.kind.as_str() {
            "sc" => Box::new(Sc::new(cfg.spacing)?),
            "fcc" => Box::new(Fcc::new(cfg.spacing)?),
            "hcp" => Box::new(Hcp::new(cfg.spacing)?),
            "square" | "hex" => bail!(
                "lattice.kind = \"{}\" is a 2D lattice, but scene.dimension = 3 (use sc, fcc or hcp)",
                cfg.kind
            ),
            k => bail!("lattice.kind = \"{k}\" is unknown; 3D lattices are sc, fcc, hcp"),
        })
    }
    fn mode(header: &Header) -> Result<StressMode> {
        match header.mode.as_deref() {
            None | Some("3d") => Ok(StressMode::ThreeD),
            Some(m) => {
                bail!("scene.mode = \"{m}\" applies to 2D scenes only; remove it for dimension 3")
            }
        }
    }
}

impl SceneDim for D2 {
    fn lattice(cfg: &LatticeConfig) -> Result<Box<dyn Lattice<D2>>> {
        Ok(match cfg.kind.as_str() {
            "square" => Box::new(Square::new(cfg.spacing, cfg.thickness())?),
            "hex" | "hexagonal" => Box::new(Hexagonal::new(cfg.spacing, cfg.thickness())?),
            "sc" | "fcc" | "hcp" => bail!(
                "lattice.kind = \"{}\" is a 3D lattice, but scene.dimension = 2 (use square or hex)",
                cfg.kind
            ),
            k => bail!("lattice.kind = \"{k}\" is unknown; 2D lattices are square, hex"),
        })
    }
    fn mode(header: &Header) -> Result<StressMode> {
        match header.mode.as_deref() {
            None | Some("plane-strain") => Ok(StressMode::PlaneStrain),
            Some("plane-stress") => Ok(StressMode::PlaneStress),
            Some(m) => bail!("scene.mode = \"{m}\" is unknown; use plane-strain or plane-stress"),
        }
    }
}

/// A named group of automata.
#[derive(Clone, Debug)]
pub struct Group {
    /// Name.
    pub name: String,
    /// Automata.
    pub members: Vec<u32>,
}

/// A measurement resolved against groups.
#[derive(Clone, Debug)]
pub enum Measure {
    /// Engineering strain between the centroids of two groups along an axis.
    Strain {
        /// Column name.
        name: String,
        /// Group indices.
        groups: [usize; 2],
        /// Axis index.
        axis: usize,
        /// Initial centroid distance, m.
        length: Real,
    },
    /// Mean stress component over a group.
    GroupStress {
        /// Column name.
        name: String,
        /// Group index.
        group: usize,
        /// Component index in `[xx, yy, zz, xy, yz, xz]`.
        component: usize,
    },
    /// Reaction of a velocity condition along an axis over an area.
    Stress {
        /// Column name.
        name: String,
        /// Velocity-condition index.
        boundary: usize,
        /// Axis index.
        axis: usize,
        /// Area, m^2.
        area: Real,
    },
}

/// A scene turned into solver inputs.
pub struct Built<D: Dim> {
    /// The packing.
    pub packing: Packing<D>,
    /// What the surface correction did (`[specimen] surface_correction`), if it ran.
    pub surface: Option<SurfaceReport>,
    /// Materials in table order.
    pub materials: Vec<IsotropicElastic>,
    /// Hardening of each material; `None` for elastic ones. When any material is
    /// plastic the scene runs the elastic-plastic model.
    pub hardening: Vec<Option<AnyHardening>>,
    /// Solver settings (time step resolved).
    pub config: SolverConfig,
    /// Steps to run.
    pub steps: u64,
    /// Groups.
    pub groups: Vec<Group>,
    /// Velocity conditions.
    pub velocity_bcs: Vec<VelocityBc>,
    /// Force conditions.
    pub force_bcs: Vec<ForceBc>,
    /// Rigid bodies.
    pub bodies: Vec<RigidBody<D>>,
    /// Measurements.
    pub measures: Vec<Measure>,
    /// The stable estimate the time step was checked against, s.
    pub stable_dt: Real,
    /// `[scene] name`.
    pub name: String,
    /// Material names in table order.
    pub material_names: Vec<String>,
    /// `[output]`.
    pub output: OutputConfig,
    /// Hash of the scene without `[run]` and `[output]` (checkpoints carry it).
    pub fingerprint: String,
}

fn vector<D: Dim>(v: &[f64], what: &str) -> Result<D::Vector> {
    if v.len() != D::N {
        bail!(
            "{what} has {} components; a {} scene needs {}",
            v.len(),
            D::NAME,
            D::N
        );
    }
    if v.iter().any(|c| !c.is_finite()) {
        bail!("{what} has a non-finite component");
    }
    Ok(D::vector(v))
}

/// Converts a shape description.
pub fn shape<D: Dim>(s: &ShapeConfig, what: &str) -> Result<Shape<D>> {
    Ok(match s {
        ShapeConfig::Box { lo, hi } => {
            let (l, h) = (
                vector::<D>(lo, &format!("{what}.lo"))?,
                vector::<D>(hi, &format!("{what}.hi"))?,
            );
            for k in 0..D::N {
                if h.get(k) <= l.get(k) {
                    bail!(
                        "{what}: hi must exceed lo in every component (component {k}: {} <= {})",
                        h.get(k),
                        l.get(k)
                    );
                }
            }
            Shape::cuboid(l, h)
        }
        ShapeConfig::Ball { centre, radius } => {
            if radius.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                bail!("{what}.radius = {radius} m; it must be > 0");
            }
            Shape::ball(vector::<D>(centre, &format!("{what}.centre"))?, *radius)
        }
        ShapeConfig::Cylinder {
            centre,
            axis,
            radius,
            half_length,
        } => {
            if !(*radius > 0.0 && *half_length > 0.0) {
                bail!("{what}: radius and half_length must be > 0");
            }
            let a = vector::<D>(axis, &format!("{what}.axis"))?;
            let norm = a.norm();
            if norm == 0.0 {
                bail!("{what}.axis must not be zero");
            }
            Shape::cylinder(
                vector::<D>(centre, &format!("{what}.centre"))?,
                a * (1.0 / norm),
                *radius,
                *half_length,
            )
        }
        ShapeConfig::HalfSpace { point, normal } => {
            let n = vector::<D>(normal, &format!("{what}.normal"))?;
            let norm = n.norm();
            if norm == 0.0 {
                bail!("{what}.normal must not be zero");
            }
            Shape::half_space(
                vector::<D>(point, &format!("{what}.point"))?,
                n * (1.0 / norm),
            )
        }
        ShapeConfig::Union { shapes } => Shape::union(
            shapes
                .iter()
                .enumerate()
                .map(|(k, s)| shape::<D>(s, &format!("{what}.shapes[{k}]")))
                .collect::<Result<_>>()?,
        ),
        ShapeConfig::Intersection { shapes } => Shape::intersection(
            shapes
                .iter()
                .enumerate()
                .map(|(k, s)| shape::<D>(s, &format!("{what}.shapes[{k}]")))
                .collect::<Result<_>>()?,
        ),
        ShapeConfig::Difference { base, minus } => shape::<D>(base, &format!("{what}.base"))?
            .difference(shape::<D>(minus, &format!("{what}.minus"))?),
    })
}

fn axis_index<D: Dim>(axis: &str, what: &str) -> Result<usize> {
    let k = match axis {
        "x" => 0,
        "y" => 1,
        "z" => 2,
        _ => bail!("{what} = \"{axis}\"; use x, y or z"),
    };
    if k >= D::N {
        bail!("{what} = \"{axis}\" does not exist in a {} scene", D::NAME);
    }
    Ok(k)
}

fn profile(c: &ComponentConfig, what: &str) -> Result<Option<Profile>> {
    Ok(match c {
        ComponentConfig::Word(w) if w == "free" => None,
        ComponentConfig::Word(w) => {
            bail!("{what} = \"{w}\"; use \"free\", a number or a table [[t, v], ...]")
        }
        ComponentConfig::Value(v) => Some(Profile::Constant(*v)),
        ComponentConfig::Table(t) => Some(Profile::Table(t.clone())),
    })
}

/// Converts a `[[body]]` table (number `k`).
fn body<D: Dim>(b: &BodyConfig, k: usize) -> Result<RigidBody<D>> {
    let what = format!("body[{k}]");
    let need = |v: &Option<Vec<f64>>, key: &str| -> Result<D::Vector> {
        let key = format!("{what}.{key}");
        match v {
            Some(v) => vector::<D>(v, &key),
            None => bail!("{key} is missing: a {} needs it", b.shape),
        }
    };
    let radius = || -> Result<Real> {
        match b.radius {
            Some(r) if r.is_finite() && r > 0.0 => Ok(r),
            Some(r) => bail!("{what}.radius = {r} m; it must be > 0"),
            None => bail!("{what}.radius is missing: a {} needs it", b.shape),
        }
    };
    let unused = |keys: &[(&str, bool)]| -> Result<()> {
        if let Some((key, _)) = keys.iter().find(|(_, given)| *given) {
            bail!("{what}.{key} does not belong to a {}", b.shape);
        }
        Ok(())
    };
    let nonzero = |v: D::Vector, key: &str| -> Result<D::Vector> {
        if v.norm() == 0.0 {
            bail!("{what}.{key} must not be zero");
        }
        Ok(v)
    };
    let shape = match b.shape.as_str() {
        "plane" => {
            unused(&[
                ("centre", b.centre.is_some()),
                ("radius", b.radius.is_some()),
                ("axis", b.axis.is_some()),
            ])?;
            let n = nonzero(need(&b.normal, "normal")?, "normal")?;
            RigidShape::plane(need(&b.point, "point")?, n)
        }
        "sphere" => {
            unused(&[
                ("point", b.point.is_some()),
                ("normal", b.normal.is_some()),
                ("axis", b.axis.is_some()),
            ])?;
            RigidShape::sphere(need(&b.centre, "centre")?, radius()?)
        }
        "cylinder" => {
            unused(&[("point", b.point.is_some()), ("normal", b.normal.is_some())])?;
            if D::N == 2 {
                if b.axis.is_some() {
                    bail!("{what}.axis: a 2D cylinder is a disc seen along z; give no axis");
                }
                RigidShape::sphere(need(&b.centre, "centre")?, radius()?)
            } else {
                let a = nonzero(need(&b.axis, "axis")?, "axis")?;
                RigidShape::cylinder(need(&b.centre, "centre")?, a, radius()?)
            }
        }
        other => {
            let hint = crate::suggest::hint(other, ["plane", "sphere", "cylinder"])
                .map_or(String::new(), |h| format!("; {h}"));
            bail!("{what}.shape = \"{other}\"; use plane, sphere or cylinder{hint}")
        }
    }
    .map_err(|e| anyhow!("{what}: {e}"))?;
    let velocity = match &b.velocity {
        None => vec![Profile::Constant(0.0); D::N],
        Some(v) => {
            if v.len() != D::N {
                bail!(
                    "{what}.velocity has {} entries; a {} scene needs {}",
                    v.len(),
                    D::NAME,
                    D::N
                );
            }
            v.iter()
                .enumerate()
                .map(|(c, x)| {
                    let key = format!("{what}.velocity[{c}]");
                    let p = profile(x, &key)?.ok_or_else(|| {
                        anyhow!("{key} = \"free\"; a body's motion is prescribed")
                    })?;
                    p.validate().map_err(|e| anyhow!("{key}: {e}"))?;
                    Ok(p)
                })
                .collect::<Result<Vec<_>>>()?
        }
    };
    let friction = b.friction.unwrap_or(Friction {
        static_coefficient: 0.0,
        kinetic_coefficient: 0.0,
    });
    friction
        .validate()
        .map_err(|e| anyhow!("{what}.friction: {e}"))?;
    Ok(RigidBody::new(b.name.clone(), shape, velocity, friction))
}

fn material(m: &MaterialConfig, k: usize) -> Result<IsotropicElastic> {
    let what = format!("material[{k}] (\"{}\")", m.name);
    let e = match (m.young, m.poisson, m.bulk, m.shear) {
        (Some(e), Some(nu), None, None) => IsotropicElastic::new(e, nu, m.density),
        (None, None, Some(k), Some(g)) => IsotropicElastic::from_bulk_shear(k, g, m.density),
        _ => bail!("{what}: give either young and poisson, or bulk and shear"),
    };
    e.with_context(|| what)
}

fn hardening(m: &MaterialConfig, e: &IsotropicElastic, k: usize) -> Result<Option<AnyHardening>> {
    let what = format!("material[{k}] (\"{}\")", m.name);
    let Some(sy) = m.yield_stress else {
        if m.hardening.is_some() && !matches!(m.hardening, Some(HardeningConfig::Swift { .. })) {
            bail!("{what}: hardening needs yield_stress");
        }
        return match &m.hardening {
            Some(HardeningConfig::Swift { k, eps0, n }) => Ok(Some(
                PowerLaw::swift(*k, *eps0, *n)
                    .with_context(|| what.clone())?
                    .into(),
            )),
            _ => Ok(None),
        };
    };
    let h: AnyHardening = match &m.hardening {
        None | Some(HardeningConfig::Perfect) => PerfectlyPlastic::new(sy)
            .with_context(|| what.clone())?
            .into(),
        Some(HardeningConfig::Linear { slope, slope_kind }) => {
            let s = match slope_kind.as_str() {
                "plastic" => HardeningSlope::Plastic(*slope),
                "tangent" => HardeningSlope::Tangent(*slope),
                "seed-eh" => HardeningSlope::SeedEh(*slope),
                other => bail!(
                    "{what}.hardening.slope_kind = \"{other}\"; use plastic, tangent or seed-eh"
                ),
            };
            LinearHardening::new(sy, s, e)
                .with_context(|| what.clone())?
                .into()
        }
        Some(HardeningConfig::Ludwik { k, n }) => PowerLaw::ludwik(sy, *k, *n)
            .with_context(|| what.clone())?
            .into(),
        Some(HardeningConfig::Swift { .. }) => {
            bail!("{what}: a Swift curve sets its own yield stress; remove yield_stress")
        }
        Some(HardeningConfig::Table { points, file }) => {
            let t = match (points.is_empty(), file) {
                (false, None) => Tabulated::new(points.iter().map(|p| (p[0], p[1])).collect()),
                (true, Some(f)) => {
                    let text = std::fs::read_to_string(f)
                        .with_context(|| format!("{what}: cannot read {f}"))?;
                    Tabulated::from_csv(&text)
                }
                _ => bail!("{what}.hardening: give either points or file"),
            }
            .with_context(|| what.clone())?;
            if (t.points().next().map_or(0.0, |p| p.1) - sy).abs() > 1e-9 * sy {
                bail!("{what}: the table must start at yield_stress = {sy} Pa");
            }
            t.into()
        }
    };
    Ok(Some(h))
}

/// Resolves a scene for dimension `D`.
/// Applies `[fracture]`'s friction and new-contact keys to the solver configuration.
fn fracture_config(f: &crate::scene::FractureConfig, config: &mut SolverConfig) -> Result<()> {
    if let Some(fr) = f.friction {
        fr.validate()
            .map_err(|e| anyhow!("in [fracture] friction: {e}"))?;
        config.friction = fr;
    }
    config.new_contacts.enabled = f.new_contacts;
    if let Some(skin) = f.contact_skin {
        if !(skin.is_finite() && skin > 0.0) {
            bail!(
                "fracture.contact_skin = {skin}; it must be finite and > 0 (a fraction of \
                 the automaton size)"
            );
        }
        config.new_contacts.skin = skin;
    }
    Ok(())
}

pub fn build<D: SceneDim>(scene: &Scene) -> Result<Built<D>> {
    if scene.materials.is_empty() {
        bail!("the scene defines no [[material]]");
    }
    let materials = scene
        .materials
        .iter()
        .enumerate()
        .map(|(k, m)| material(m, k))
        .collect::<Result<Vec<_>>>()?;
    let hardening = scene
        .materials
        .iter()
        .zip(&materials)
        .enumerate()
        .map(|(k, (m, e))| hardening(m, e, k))
        .collect::<Result<Vec<_>>>()?;
    let mode = D::mode(&scene.scene)?;
    let lattice = D::lattice(&scene.lattice).context("in [lattice]")?;
    let orientation = D::rotation_from_degrees(&scene.lattice.orientation).ok_or_else(|| {
        anyhow!(
            "lattice.orientation has {} angles; a {} scene takes {}",
            scene.lattice.orientation.len(),
            D::NAME,
            if D::N == 2 { "[theta]" } else { "[z, y, x]" }
        )
    })?;
    let spec = shape::<D>(&scene.specimen.shape, "specimen.shape")?;
    let mut regions = Vec::new();
    for (k, r) in scene.regions.iter().enumerate() {
        let id = scene
            .materials
            .iter()
            .position(|m| m.name == r.material)
            .ok_or_else(|| {
                anyhow!(
                    "region[{k}].material = \"{}\" is not a defined material",
                    r.material
                )
            })?;
        regions.push((
            shape::<D>(&r.shape, &format!("region[{k}].shape"))?,
            id as u16,
        ));
    }
    check_size::<D>(&spec, lattice.as_ref(), scene.lattice.thickness())?;
    let mut packing = SpecimenBuilder::new(lattice.as_ref(), spec)
        .orientation(orientation)
        .regions(regions)
        .build()
        .context("in [specimen]: generating the lattice sites")?;
    let surface = scene
        .specimen
        .surface_correction
        .then(|| correct_surface(&mut packing));
    let (lo, hi) = mca_core::math::bounds::<D>(&packing.positions).expect("non-empty packing");
    let d = packing.spacing;
    let mut groups = Vec::new();
    for (k, g) in scene.groups.iter().enumerate() {
        let what = format!("group[{k}] (\"{}\")", g.name);
        if groups.iter().any(|h: &Group| h.name == g.name) {
            bail!("{what}: the name is used twice");
        }
        let members: Vec<u32> = match (&g.shape, &g.side) {
            (Some(s), None) => {
                if g.layers.is_some() {
                    bail!("{what}: layers applies to side groups only; remove it or use side");
                }
                let s = shape::<D>(s, &format!("{what}.shape"))?;
                (0..packing.len() as u32)
                    .filter(|&a| s.contains(&packing.positions[a as usize]))
                    .collect()
            }
            (None, Some(side)) => {
                let (ax, max) = match side.split_once('-') {
                    Some((a, "min")) => (axis_index::<D>(a, &format!("{what}.side"))?, false),
                    Some((a, "max")) => (axis_index::<D>(a, &format!("{what}.side"))?, true),
                    _ => bail!("{what}.side = \"{side}\"; use e.g. y-min or x-max"),
                };
                let depth = g.layers.unwrap_or(0.5) * d;
                (0..packing.len() as u32)
                    .filter(|&a| {
                        let c = packing.positions[a as usize].get(ax);
                        if max {
                            c >= hi.get(ax) - depth
                        } else {
                            c <= lo.get(ax) + depth
                        }
                    })
                    .collect()
            }
            _ => bail!("{what}: give exactly one of shape or side"),
        };
        if members.is_empty() {
            bail!("{what} selects no automaton");
        }
        groups.push(Group {
            name: g.name.clone(),
            members,
        });
    }
    let find = |name: &str, what: &str| -> Result<usize> {
        groups.iter().position(|g| g.name == name).ok_or_else(|| {
            let hint = crate::suggest::hint(name, groups.iter().map(|g| g.name.as_str()))
                .map_or(String::new(), |h| format!("; {h}"));
            anyhow!("{what} = \"{name}\" is not a defined [[group]]{hint}")
        })
    };
    let mut velocity_bcs = Vec::new();
    for (k, b) in scene.boundaries.iter().enumerate() {
        let what = format!("boundary[{k}]");
        let g = find(&b.group, &format!("{what}.group"))?;
        if b.velocity.len() != D::N {
            bail!(
                "{what}.velocity has {} entries; a {} scene needs {}",
                b.velocity.len(),
                D::NAME,
                D::N
            );
        }
        let components = b
            .velocity
            .iter()
            .enumerate()
            .map(|(c, v)| profile(v, &format!("{what}.velocity[{c}]")))
            .collect::<Result<Vec<_>>>()?;
        velocity_bcs.push(VelocityBc {
            name: b.group.clone(),
            group: groups[g].members.clone(),
            components,
            fix_rotation: b.fix_rotation,
        });
    }
    let mut force_bcs = Vec::new();
    for (k, l) in scene.loads.iter().enumerate() {
        let what = format!("load[{k}]");
        let g = find(&l.group, &format!("{what}.group"))?;
        if l.force.len() != D::N {
            bail!(
                "{what}.force has {} entries; a {} scene needs {}",
                l.force.len(),
                D::NAME,
                D::N
            );
        }
        let components = l
            .force
            .iter()
            .enumerate()
            .map(|(c, v)| profile(v, &format!("{what}.force[{c}]")))
            .collect::<Result<Vec<_>>>()?;
        force_bcs.push(ForceBc {
            name: l.group.clone(),
            group: groups[g].members.clone(),
            components,
        });
    }
    let bodies = scene
        .bodies
        .iter()
        .enumerate()
        .map(|(k, b)| body::<D>(b, k))
        .collect::<Result<Vec<_>>>()?;
    for (k, b) in bodies.iter().enumerate() {
        if bodies[..k].iter().any(|o| o.name == b.name) {
            bail!(
                "body[{k}].name = \"{}\" is used by another [[body]]",
                b.name
            );
        }
    }
    if !bodies.is_empty() && scene.run.solver == crate::scene::SolverKind::Static {
        bail!("body[0]: rigid bodies need the explicit solver; remove run.solver = \"static\"");
    }
    // Time step.
    let r0 = packing
        .pairs
        .iter()
        .map(|p| p.q0[0] + p.q0[1])
        .fold(Real::INFINITY, Real::min)
        .min(d);
    let cp = materials
        .iter()
        .map(|m| m.split(mode).p_wave)
        .fold(0.0, Real::max);
    let couple_factors = SolverConfig::new(mode, 1.0).couple_factors;
    let estimate = if bodies.is_empty() {
        mca_core::solver::estimate_stable_step(&packing, &materials, couple_factors)
    } else {
        mca_core::solver::estimate_stable_step_rigid(&packing, &materials, couple_factors, mode)
    };
    let stable_dt = estimate.dt;
    if !(stable_dt.is_finite() && stable_dt > 0.0) {
        // Name the material of the automaton that sets the step, so the error points at it.
        let m = packing
            .materials
            .get(estimate.automaton)
            .map_or(0, |&m| m as usize);
        let name = scene.materials.get(m).map_or("", |x| x.name.as_str());
        bail!(
            "material[{m}] (\"{name}\"): the stable time step estimate is {stable_dt:e} s \
             (automaton {}, r0 = {r0:.4e} m, c_P = {cp:.4e} m/s), so no time step fits; check \
             its density and moduli, the lattice spacing and the thickness for extreme values",
            estimate.automaton
        );
    }
    let run = &scene.run;
    if !(run.safety > 0.0 && run.safety <= 0.5) {
        bail!(
            "run.safety = {}; it must be in (0, 0.5] (\"auto\" takes safety / 0.5 of the \
             stable estimate, which is 0.67-0.79 of the exact critical step)",
            run.safety
        );
    }
    let dt = match &run.time_step {
        TimeStepConfig::Word(w) if w == "auto" => run.safety / 0.5 * stable_dt,
        TimeStepConfig::Word(w) => {
            bail!("run.time_step = \"{w}\"; use \"auto\" or a value in seconds")
        }
        TimeStepConfig::Value(v) => {
            if v.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                bail!("run.time_step = {v} s; it must be > 0");
            }
            if *v > stable_dt {
                bail!(
                    "run.time_step = {v:.4e} s is above the stable limit {stable_dt:.4e} s \
                     (set by automaton {}, {:.0} % rotational; r0 = {r0:.4e} m, \
                     c_P = {cp:.1} m/s); lower it or use \"auto\"",
                    estimate.automaton,
                    100.0 * estimate.rotational_share
                );
            }
            *v
        }
    };
    let steps = match (run.steps, run.duration) {
        (Some(n), None) => n,
        (None, Some(t)) if t > 0.0 => {
            let n = (t / dt).ceil();
            if n > MAX_STEPS {
                bail!(
                    "run.duration = {t:e} s takes {n:.3e} steps of {dt:.4e} s, more than the \
                     {MAX_STEPS:.0e} a run can count exactly; shorten the duration or check \
                     the materials and lattice that set the step"
                );
            }
            n as u64
        }
        (None, Some(t)) => bail!("run.duration = {t} s; it must be > 0"),
        _ => bail!("[run] needs exactly one of steps or duration"),
    };
    let d_ok = run.damping.local >= 0.0 && run.damping.local < 1.0 && run.damping.viscous >= 0.0;
    if !d_ok {
        bail!("run.damping: local must be in [0, 1) and viscous >= 0");
    }
    let mut config = SolverConfig::new(mode, dt);
    config.mean_stress = run.mean_stress.unwrap_or_default();
    if let MeanStressScheme::Converged { tol, max_sweeps }
    | MeanStressScheme::Chebyshev { tol, max_sweeps } = config.mean_stress
    {
        if tol.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) || max_sweeps == 0 {
            bail!("run.mean_stress: tol must be > 0 and max_sweeps >= 1");
        }
    }
    config.pivot_start = run.pivot_start;
    config.damping = run.damping;
    if let Some(t) = run.plastic_tolerance {
        if !(t > 0.0 && t < 1.0) {
            bail!("run.plastic_tolerance = {t}; it must be in (0, 1) (a relative stress)");
        }
        config.plastic.tol = t;
    }
    if let Some(m) = run.plastic_max_passes {
        if m == 0 {
            bail!("run.plastic_max_passes = 0; it must be at least 1");
        }
        config.plastic.max_passes = m;
    }
    if let Some(f) = &scene.fracture {
        fracture_config(f, &mut config)?;
    }
    // Measures.
    let mut measures = Vec::new();
    for (k, m) in scene.measures.iter().enumerate() {
        let what = format!("measure[{k}]");
        measures.push(match m {
            MeasureConfig::Strain {
                name,
                groups: gs,
                axis,
            } => {
                let a = find(&gs[0], &format!("{what}.groups[0]"))?;
                let b = find(&gs[1], &format!("{what}.groups[1]"))?;
                let ax = axis_index::<D>(axis, &format!("{what}.axis"))?;
                let ca = centroid::<D>(&packing, &groups[a].members);
                let cb = centroid::<D>(&packing, &groups[b].members);
                let length = (cb.get(ax) - ca.get(ax)).abs();
                if length == 0.0 {
                    bail!("{what}: the two groups have the same centroid along {axis}");
                }
                Measure::Strain {
                    name: name.clone(),
                    groups: [a, b],
                    axis: ax,
                    length,
                }
            }
            MeasureConfig::Stress {
                name,
                group,
                axis,
                area,
            } => {
                let boundary = scene
                    .boundaries
                    .iter()
                    .position(|b| &b.group == group)
                    .ok_or_else(|| anyhow!("{what}.group = \"{group}\" has no [[boundary]]"))?;
                let ax = axis_index::<D>(axis, &format!("{what}.axis"))?;
                let area = match area {
                    Some(a) if *a > 0.0 => *a,
                    Some(a) => bail!("{what}.area = {a}; it must be > 0"),
                    None => cross_section::<D>(&packing, ax),
                };
                Measure::Stress {
                    name: name.clone(),
                    boundary,
                    axis: ax,
                    area,
                }
            }
            MeasureConfig::GroupStress {
                name,
                group,
                component,
            } => {
                let g = find(group, &format!("{what}.group"))?;
                let names = ["xx", "yy", "zz", "xy", "yz", "xz"];
                let c = names.iter().position(|n| n == component).ok_or_else(|| {
                    anyhow!("{what}.component = \"{component}\"; use one of {names:?}")
                })?;
                Measure::GroupStress {
                    name: name.clone(),
                    group: g,
                    component: c,
                }
            }
        });
    }
    Ok(Built {
        surface,
        packing,
        materials,
        hardening,
        config,
        steps,
        groups,
        velocity_bcs,
        force_bcs,
        bodies,
        measures,
        stable_dt,
        name: scene.scene.name.clone(),
        material_names: scene.materials.iter().map(|m| m.name.clone()).collect(),
        output: scene.output.clone(),
        fingerprint: crate::checkpoint::fingerprint(scene),
    })
}

/// The most steps a duration may take: 2^53, the largest count a step number in
/// `f64` (time, frames) holds exactly.
const MAX_STEPS: Real = 9_007_199_254_740_992.0;

/// Bytes of solver and packing memory per automaton, with margin, for the guard
/// against specimens that cannot fit (3D: about 6 pairs per automaton).
const BYTES_PER_AUTOMATON: [f64; 2] = [1500.0, 3000.0];

/// Available memory, bytes (`MemAvailable` of `/proc/meminfo`).
fn available_memory() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024.0)
}

/// Refuses a specimen whose automata would not fit into memory, before generating it.
fn check_size<D: Dim>(spec: &Shape<D>, lattice: &dyn Lattice<D>, thickness: Real) -> Result<()> {
    let Some((lo, hi)) = spec.bounds() else {
        return Ok(());
    };
    let box_measure: Real = (0..D::N)
        .map(|k| (hi.get(k) - lo.get(k)).max(0.0))
        .product();
    let measure = spec.volume().unwrap_or(box_measure).min(box_measure);
    let per_site = lattice.cell_volume() / if D::N == 2 { thickness } else { 1.0 };
    let estimate = measure / per_site;
    let bytes = estimate * BYTES_PER_AUTOMATON[D::N - 2];
    let limit = available_memory().unwrap_or(64e9);
    if bytes.is_nan() || bytes > limit {
        bail!(
            "specimen.shape with lattice.spacing = {:e} m would hold about {estimate:.2e} automata, \
             needing about {:.1} GiB; {:.1} GiB are available: use a larger spacing or a smaller \
             specimen",
            lattice.spacing(),
            bytes / 2f64.powi(30),
            limit / 2f64.powi(30)
        );
    }
    Ok(())
}

fn centroid<D: Dim>(p: &Packing<D>, members: &[u32]) -> D::Vector {
    let mut c = D::Vector::zero();
    for &m in members {
        c += p.positions[m as usize];
    }
    c * (1.0 / members.len() as Real)
}

/// Cross-section of a prismatic specimen normal to `axis`: its volume over its
/// [`layer_height`] along the axis, m^2 (m in 2D, times the thickness).
pub fn cross_section<D: Dim>(p: &Packing<D>, axis: usize) -> Real {
    let volume: Real = p.volumes.iter().sum();
    volume / layer_height(p, axis)
}

/// Height of a specimen along `axis`, m: the number of distinct layers of centres along
/// the axis times their mean spacing (exact for lattices whose layers are equally spaced
/// along the axis); the spacing for a single layer.
pub fn layer_height<D: Dim>(p: &Packing<D>, axis: usize) -> Real {
    let mut levels: Vec<Real> = p.positions.iter().map(|x| x.get(axis)).collect();
    levels.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let tol = 1e-6 * p.spacing;
    levels.dedup_by(|a, b| (*a - *b).abs() <= tol);
    if levels.len() > 1 {
        let span = levels[levels.len() - 1] - levels[0];
        span * levels.len() as Real / (levels.len() - 1) as Real
    } else {
        p.spacing
    }
}
