//! The scene file: a TOML document describing a whole simulation.
//!
//! Every table rejects unknown keys. Units are SI throughout (m, s, Pa, kg/m^3, N).
//! See `docs/scene-reference.md` for every key.

use serde::{Deserialize, Serialize};

/// A complete scene.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Name and dimension.
    pub scene: Header,
    /// Material table; automata refer to materials by name through `region`.
    #[serde(rename = "material")]
    pub materials: Vec<MaterialConfig>,
    /// The initial packing.
    pub lattice: LatticeConfig,
    /// Specimen shape.
    pub specimen: SpecimenConfig,
    /// Material regions (later entries win); automata outside every region get the
    /// first material.
    #[serde(default, rename = "region")]
    pub regions: Vec<RegionConfig>,
    /// Named groups of automata.
    #[serde(default, rename = "group")]
    pub groups: Vec<GroupConfig>,
    /// Prescribed velocities.
    #[serde(default, rename = "boundary")]
    pub boundaries: Vec<BoundaryConfig>,
    /// Prescribed forces.
    #[serde(default, rename = "load")]
    pub loads: Vec<LoadConfig>,
    /// Rigid bodies (walls, platens, indenters) in frictional contact with the automata.
    #[serde(default, rename = "body", skip_serializing_if = "Vec::is_empty")]
    pub bodies: Vec<BodyConfig>,
    /// Run control.
    pub run: RunConfig,
    /// Outputs.
    #[serde(default)]
    pub output: OutputConfig,
    /// Derived measurements written to the CSV series.
    #[serde(default, rename = "measure")]
    pub measures: Vec<MeasureConfig>,
    /// Pair switching (fracture, unlinked contacts, bonding). Without it no pair ever
    /// switches and the solver compiles no switching code.
    #[serde(default)]
    pub fracture: Option<FractureConfig>,
}

/// `[fracture]`: the switching criterion, the friction of unlinked contacts and
/// optional re-bonding.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FractureConfig {
    /// When a linked pair breaks.
    pub criterion: CriterionConfig,
    /// Coulomb friction of unlinked contacts (default `mu_s = mu_k = 0.5`).
    #[serde(default)]
    pub friction: Option<mca_core::solver::Friction>,
    /// Re-bonding of closed, compressed unlinked pairs (off without this table).
    #[serde(default)]
    pub bonding: Option<BondingConfig>,
    /// Names of the materials whose pairs can break (default: all); a pair touching
    /// any other material never breaks (grips, platens).
    #[serde(default)]
    pub materials: Option<Vec<String>>,
    /// Search for new contacts between automata that are not pairs of the packing
    /// (crack faces meeting, fragments or bodies colliding; formulation 9.2).
    #[serde(default)]
    pub new_contacts: bool,
    /// Skin of that search as a fraction of the automaton size (default 0.25).
    #[serde(default)]
    pub contact_skin: Option<f64>,
}

/// A fracture criterion, tagged by `kind`. Stresses in Pa, tension positive.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum CriterionConfig {
    /// Largest principal pair stress reaches `tensile_strength`.
    MaxNormalStress {
        /// Uniaxial tensile strength, Pa.
        tensile_strength: f64,
    },
    /// Mohr-Coulomb with cohesion (Pa), friction angle (degrees) and an optional
    /// tension cut-off (Pa), on the pair's face (`plane = "face"`, default) or on the
    /// pair stress tensor (`plane = "tensor"`).
    MohrCoulomb {
        /// Cohesion, Pa.
        cohesion: f64,
        /// Friction angle, degrees.
        friction_angle: f64,
        /// Tension cut-off, Pa.
        #[serde(default)]
        tension_cutoff: Option<f64>,
        /// `face` or `tensor`.
        #[serde(default)]
        plane: Option<String>,
    },
    /// Drucker-Prager on the pair stress tensor: uniaxial compressive strength (Pa)
    /// and the compression/tension strength ratio (>= 1).
    DruckerPrager {
        /// Uniaxial compressive strength, Pa.
        compressive_strength: f64,
        /// `sigma_c / sigma_t`.
        strength_ratio: f64,
    },
    /// No pair breaks; unlinked contacts (and new contacts) only.
    None,
}

/// `[fracture.bonding]`: a closed unlinked pair compressed by at least `stress` (Pa)
/// for `steps` consecutive steps becomes linked again.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondingConfig {
    /// Compressive normal stress, Pa (> 0).
    pub stress: f64,
    /// Consecutive closed steps (>= 1).
    pub steps: u32,
}

/// `[scene]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// Free-text name.
    #[serde(default)]
    pub name: String,
    /// 2 or 3.
    pub dimension: u8,
    /// 2D only: `plane-strain` (default) or `plane-stress`.
    #[serde(default)]
    pub mode: Option<String>,
}

/// `[[material]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialConfig {
    /// Name used by regions.
    pub name: String,
    /// Young's modulus, Pa (or give `bulk` and `shear`).
    #[serde(default)]
    pub young: Option<f64>,
    /// Poisson's ratio.
    #[serde(default)]
    pub poisson: Option<f64>,
    /// Bulk modulus, Pa.
    #[serde(default)]
    pub bulk: Option<f64>,
    /// Shear modulus, Pa.
    #[serde(default)]
    pub shear: Option<f64>,
    /// Density, kg/m^3.
    pub density: f64,
    /// Initial yield stress, Pa: makes the material elastic-plastic (von Mises with the
    /// Wilkins radial return).
    #[serde(default)]
    pub yield_stress: Option<f64>,
    /// Hardening curve (default: perfectly plastic).
    #[serde(default)]
    pub hardening: Option<HardeningConfig>,
}

/// A hardening curve, tagged by `kind`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum HardeningConfig {
    /// No hardening.
    Perfect,
    /// Linear: the slope in Pa and what it means (`plastic`: H = d sigma_y / d eps_p;
    /// `tangent`: E_t of the uniaxial curve; `seed-eh`: slope of the equivalent stress
    /// against total equivalent strain, as in the seed's code).
    Linear {
        /// Slope, Pa.
        slope: f64,
        /// `plastic`, `tangent` or `seed-eh`.
        slope_kind: String,
    },
    /// Ludwik `sigma_y = sigma_y0 + k eps_p^n`.
    Ludwik {
        /// `k`, Pa.
        k: f64,
        /// Exponent.
        n: f64,
    },
    /// Swift `sigma_y = k (eps0 + eps_p)^n` (the yield stress is then `k eps0^n`).
    Swift {
        /// `k`, Pa.
        k: f64,
        /// `eps0`.
        eps0: f64,
        /// Exponent.
        n: f64,
    },
    /// Piecewise-linear `[eps_p, sigma_y]` points, inline or from a CSV file.
    Table {
        /// Inline points.
        #[serde(default)]
        points: Vec<[f64; 2]>,
        /// CSV file (two columns, optional header), relative to the scene file's folder.
        #[serde(default)]
        file: Option<String>,
    },
}

/// `[lattice]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeConfig {
    /// `sc`, `fcc`, `hcp` (3D) or `square`, `hex` (2D).
    pub kind: String,
    /// Automaton size (nearest-neighbour distance), m.
    pub spacing: f64,
    /// Lattice orientation in degrees: `[theta]` in 2D, `[z, y, x]` in 3D.
    #[serde(default)]
    pub orientation: Vec<f64>,
    /// Out-of-plane thickness of 2D scenes, m (default 1 m; refused in 3D).
    #[serde(default)]
    pub thickness: Option<f64>,
}

impl LatticeConfig {
    /// The out-of-plane thickness of a 2D scene, m.
    pub fn thickness(&self) -> f64 {
        self.thickness.unwrap_or(1.0)
    }
}

/// A shape, tagged by `type`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ShapeConfig {
    /// Axis-aligned box `[lo, hi]`.
    Box {
        /// Lower corner, m.
        lo: Vec<f64>,
        /// Upper corner, m.
        hi: Vec<f64>,
    },
    /// Disc (2D) or sphere (3D).
    Ball {
        /// Centre, m.
        centre: Vec<f64>,
        /// Radius, m.
        radius: f64,
    },
    /// Cylinder about an axis (a slab in 2D).
    Cylinder {
        /// Centre, m.
        centre: Vec<f64>,
        /// Axis direction.
        axis: Vec<f64>,
        /// Radius, m.
        radius: f64,
        /// Half length along the axis, m.
        half_length: f64,
    },
    /// Points with `(x - point) . normal <= 0`.
    HalfSpace {
        /// A point on the plane, m.
        point: Vec<f64>,
        /// Outward normal.
        normal: Vec<f64>,
    },
    /// Points in any member.
    Union {
        /// Members.
        shapes: Vec<ShapeConfig>,
    },
    /// Points in every member.
    Intersection {
        /// Members.
        shapes: Vec<ShapeConfig>,
    },
    /// Points of `base` not in `minus` (a plate with a hole, a notch).
    Difference {
        /// The shape to cut from.
        base: Box<ShapeConfig>,
        /// The shape cut away.
        minus: Box<ShapeConfig>,
    },
}

/// `[specimen]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpecimenConfig {
    /// The specimen's shape.
    pub shape: ShapeConfig,
    /// Scale the faces of the pairs between surface automata so that free faces carry
    /// their share of in-plane stress (`docs/surface-correction.md`; default false).
    #[serde(default)]
    pub surface_correction: bool,
}

/// `[[region]]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionConfig {
    /// Material name.
    pub material: String,
    /// Where it applies.
    pub shape: ShapeConfig,
}

/// `[[group]]`: by shape, or the automata within `layers` automaton sizes of a side
/// (`x-min`, `x-max`, `y-min`, ...).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroupConfig {
    /// Name used by boundaries, loads and measures.
    pub name: String,
    /// Select by shape.
    #[serde(default)]
    pub shape: Option<ShapeConfig>,
    /// Select by side of the specimen, e.g. `y-max`.
    #[serde(default)]
    pub side: Option<String>,
    /// Depth of a side selection in automaton sizes (default 0.5: the outer layer).
    #[serde(default)]
    pub layers: Option<f64>,
}

/// A velocity or force component: `"free"`, a number, or a table `[[t, value], ...]`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum ComponentConfig {
    /// `"free"`.
    Word(String),
    /// A constant.
    Value(f64),
    /// Piecewise-linear table of `[time, value]`.
    Table(Vec<[f64; 2]>),
}

/// `[[boundary]]`: prescribed velocity components of a group.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoundaryConfig {
    /// Group name.
    pub group: String,
    /// One entry per component, m/s.
    pub velocity: Vec<ComponentConfig>,
    /// Hold rotations at zero.
    #[serde(default)]
    pub fix_rotation: bool,
}

/// `[[load]]`: prescribed total force on a group.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadConfig {
    /// Group name.
    pub group: String,
    /// One entry per component, N.
    pub force: Vec<ComponentConfig>,
}

/// `[[body]]`: a rigid body moved by a prescribed velocity. Geometry keys by shape:
/// `plane` takes `point` and `normal` (pointing out of the wall, towards the specimen);
/// `sphere` (a disc in 2D) takes `centre` and `radius`; `cylinder` takes `centre`,
/// `axis` and `radius` in 3D, and in 2D `centre` and `radius` (a disc).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyConfig {
    /// Name used by the series columns (`body_<name>_fx`, ...).
    pub name: String,
    /// `plane`, `sphere` or `cylinder`.
    pub shape: String,
    /// A point of a plane, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<Vec<f64>>,
    /// Outward normal of a plane (any length but zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<Vec<f64>>,
    /// Centre of a sphere or disc, a point of a cylinder's axis, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub centre: Option<Vec<f64>>,
    /// Radius of a sphere, disc or cylinder, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
    /// Axis direction of a 3D cylinder.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub axis: Option<Vec<f64>>,
    /// Velocity, one entry per component (a number or a `[[t, v], ...]` table), m/s;
    /// default at rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Vec<ComponentConfig>>,
    /// Coulomb friction with the automata (default frictionless).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<mca_core::solver::Friction>,
}

/// A time step: `"auto"` or seconds.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum TimeStepConfig {
    /// `"auto"`.
    Word(String),
    /// Seconds.
    Value(f64),
}

/// `[run]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// Number of steps (or give `duration`).
    #[serde(default)]
    pub steps: Option<u64>,
    /// Simulated time, s.
    #[serde(default)]
    pub duration: Option<f64>,
    /// `"auto"` (default) or a value in s.
    #[serde(default = "auto")]
    pub time_step: TimeStepConfig,
    /// Safety factor of `"auto"`: `dt = (safety / 0.5)` times the stable estimate of the
    /// stiffest automaton (`mca_core::solver::estimate_stable_step`, 0.67-0.79 of the
    /// exact critical step); default 0.3, at most 0.5 (for `nu = 0.3`, FCC: about
    /// `0.28 r0 / c_P`).
    #[serde(default = "safety")]
    pub safety: f64,
    /// Pivot scheme (default converged, tol 1e-4).
    #[serde(default)]
    pub mean_stress: Option<mca_core::solver::MeanStressScheme>,
    /// Start of the pivot sweeps (default: extrapolated from the last steps).
    #[serde(default)]
    pub pivot_start: mca_core::solver::PivotStart,
    /// Damping.
    #[serde(default)]
    pub damping: mca_core::solver::Damping,
    /// `"explicit"` (default): damped explicit dynamics; `"static"`: load-stepped
    /// quasi-static solution of the linear elastic system (elastic scenes only).
    #[serde(default)]
    pub solver: SolverKind,
    /// Load steps of a static run (default 10): the prescribed displacements (time
    /// integrals of the boundary velocities) and the loads at `k / load_steps` of the
    /// run's duration, one series row each.
    #[serde(default)]
    pub load_steps: Option<u64>,
    /// Linear solver of a static run: `"auto"` (default; iterative for 3D specimens
    /// above `mca_core::implicit::AUTO_ITERATIVE_3D` automata and 2D ones above
    /// `AUTO_ITERATIVE_2D`), `"direct"` (sparse `LDL^T`) or `"iterative"` (conjugate
    /// gradients on the condensed stiffness).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_solver: Option<LinearSolverKind>,
    /// Relative residual at which the iterative solver stops (default `1e-10`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_tolerance: Option<f64>,
    /// Most iterations of the iterative solver (default 5000).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_max_iterations: Option<usize>,
    /// Preconditioner of the iterative solver: `"amg"` (default, smoothed aggregation)
    /// or `"block-jacobi"`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preconditioner: Option<PreconditionerKind>,
    /// Stopping tolerance of the consistent plastic return: the largest accepted
    /// relative difference between an automaton's gathered equivalent stress and its
    /// returned one (default `1e-5`; elastic-plastic scenes only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plastic_tolerance: Option<f64>,
    /// Most corrector passes of the plastic return per step (default 50; 1 is the single
    /// pair-consistent pass of formulation 6.3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plastic_max_passes: Option<u32>,
    /// Worker threads of the step loop (default: `RAYON_NUM_THREADS`, else all cores;
    /// `mca run --threads` overrides). Results do not depend on it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threads: Option<usize>,
}

/// `[run] linear_solver`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LinearSolverKind {
    /// By size and dimension.
    #[default]
    Auto,
    /// Sparse factorization.
    Direct,
    /// Preconditioned conjugate gradients.
    Iterative,
}

/// `[run] preconditioner`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PreconditionerKind {
    /// Smoothed-aggregation multigrid.
    #[default]
    Amg,
    /// Block Jacobi.
    BlockJacobi,
}

/// `[run] solver`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// Explicit dynamics (velocity Verlet), damped for quasi-static loading.
    #[default]
    Explicit,
    /// Load-stepped linear static solution (sparse factorization).
    Static,
}

impl SolverKind {
    /// `explicit` or `static`.
    pub fn name(self) -> &'static str {
        match self {
            SolverKind::Explicit => "explicit",
            SolverKind::Static => "static",
        }
    }
}

fn auto() -> TimeStepConfig {
    TimeStepConfig::Word("auto".into())
}
fn safety() -> f64 {
    0.3
}

/// `[output]`.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Write a CSV row every this many steps (0: only the first and last).
    #[serde(default = "every")]
    pub every: u64,
    /// Write a VTU frame (ParaView, listed in `frames.pvd`) every this many steps and
    /// at the last step (0: no frames).
    #[serde(default)]
    pub vtk_every: u64,
    /// With VTU frames, also write the linked pairs as line cells (`pairs.pvd`).
    #[serde(default)]
    pub vtk_pairs: bool,
    /// Append an extended-XYZ frame (OVITO) to `automata.xyz` every this many steps
    /// and at the last step (0: none).
    #[serde(default)]
    pub xyz_every: u64,
    /// Write PNG and SVG plots of the loading curve (or the energies) at the end.
    #[serde(default = "yes")]
    pub plots: bool,
}

fn every() -> u64 {
    100
}
fn yes() -> bool {
    true
}

impl Default for OutputConfig {
    fn default() -> Self {
        OutputConfig {
            every: every(),
            vtk_every: 0,
            vtk_pairs: false,
            xyz_every: 0,
            plots: true,
        }
    }
}

/// `[[measure]]`: a derived quantity in the CSV series.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum MeasureConfig {
    /// Engineering strain between two groups along an axis: change of the distance of
    /// their centroids over its initial value.
    Strain {
        /// Column name.
        name: String,
        /// The two groups.
        groups: [String; 2],
        /// `x`, `y` or `z`.
        axis: String,
    },
    /// Reaction force of a boundary's group along an axis over an area (Pa). Without an
    /// area, the specimen's cross-section normal to the axis (volume over height).
    Stress {
        /// Column name.
        name: String,
        /// Group of a `[[boundary]]`.
        group: String,
        /// `x`, `y` or `z`.
        axis: String,
        /// Area, m^2 (2D: length times thickness).
        #[serde(default)]
        area: Option<f64>,
    },
    /// Volume-weighted mean of one component of the automata's average stress over a
    /// group (Pa): a gauge-section stress, free of the surface layer.
    GroupStress {
        /// Column name.
        name: String,
        /// Group name.
        group: String,
        /// `xx`, `yy`, `zz`, `xy`, `yz` or `xz`.
        component: String,
    },
}

impl Scene {
    /// Makes the relative file names of the scene (hardening tables) relative to
    /// `dir`, the folder of the scene file.
    pub fn resolve_paths(&mut self, dir: &std::path::Path) {
        for m in &mut self.materials {
            if let Some(HardeningConfig::Table { file: Some(f), .. }) = &mut m.hardening {
                if std::path::Path::new(f.as_str()).is_relative() {
                    *f = dir.join(f.as_str()).to_string_lossy().into_owned();
                }
            }
        }
    }
}
