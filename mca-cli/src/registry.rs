//! The one place where a scene's choices become a monomorphised solver: dimension ×
//! response function × switching criterion. One dynamic choice per run, none per pair.

use crate::build::{build, Built, SceneDim};
use crate::estimate::{self, Estimate};
use crate::runner::{self, RunOptions, RunReport};
use crate::scene::{CriterionConfig, FractureConfig, Scene, SolverKind};
use crate::state_codec::StateCodec;
use crate::static_run;
use anyhow::{bail, Result};
use mca_core::math::{Dim, D2, D3};
use mca_core::response::ResponseFunction;
use mca_core::solver::Solver;
use mca_core::switching::{Never, SwitchingCriterion};
use mca_lattice::SurfaceReport;
use mca_models::fracture::{
    Bonding, Breakable, DruckerPrager, MaxNormalStress, MohrCoulomb, Plane, Unbreakable,
};
use mca_models::plastic::{PerfectlyPlastic, PlasticMaterial, VonMisesWilkins};
use mca_models::LinearElastic;

/// Counts and estimates of a scene, for `mca check` and the run summary.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SceneInfo {
    /// `3d`, `2d-plane-strain` or `2d-plane-stress`.
    pub dimension: String,
    /// Lattice name.
    pub lattice: String,
    /// `elastic` or `elastic-plastic`.
    pub model: String,
    /// Number of automata.
    pub automata: usize,
    /// Number of pairs.
    pub pairs: usize,
    /// Time step, s.
    pub time_step: f64,
    /// Stable limit the time step was checked against, s.
    pub stable_time_step: f64,
    /// Steps.
    pub steps: u64,
    /// Simulated time, s.
    pub duration: f64,
    /// Groups and their sizes.
    pub groups: Vec<(String, usize)>,
    /// `explicit` or `static` (then `steps` counts load steps).
    pub solver: String,
    /// Memory and run time of the explicit solver (`mca check` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate: Option<Estimate>,
    /// Run time of the static solver (`mca check` of a `solver = "static"` scene).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_estimate: Option<static_run::StaticEstimate>,
    /// What the surface correction did, when the scene asks for it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surface_correction: Option<SurfaceReport>,
}

fn info<D: Dim>(b: &Built<D>, model: &str) -> SceneInfo {
    SceneInfo {
        dimension: b.config.mode.name().into(),
        lattice: b.packing.lattice.clone(),
        model: model.into(),
        automata: b.packing.len(),
        pairs: b.packing.pairs.len(),
        time_step: b.config.dt,
        stable_time_step: b.stable_dt,
        steps: b.steps,
        duration: b.steps as f64 * b.config.dt,
        groups: b
            .groups
            .iter()
            .map(|g| (g.name.clone(), g.members.len()))
            .collect(),
        solver: SolverKind::Explicit.name().into(),
        estimate: None,
        static_estimate: None,
        surface_correction: b.surface.clone(),
    }
}

/// The elastic-plastic model of a scene: elastic materials get a yield stress no
/// state reaches.
pub fn plastic_model(b: &Built<impl mca_core::math::Dim>) -> Result<VonMisesWilkins> {
    let mats = b
        .materials
        .iter()
        .zip(&b.hardening)
        .map(|(e, h)| {
            let h = match h {
                Some(h) => h.clone(),
                None => PerfectlyPlastic::new(f64::MAX)?.into(),
            };
            Ok(PlasticMaterial::new(*e, h))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(VonMisesWilkins::new(mats)?)
}

/// What to do with a scene's solver.
enum Job<'a> {
    Run(&'a RunOptions),
    Check,
}

/// What a job produced.
enum Outcome {
    Ran(Box<RunReport>),
    Checked(Estimate),
}

fn job<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    b: &Built<D>,
    s: &mut Solver<D, R, S>,
    job: &Job,
) -> Result<Outcome>
where
    R::State: StateCodec,
{
    Ok(match job {
        Job::Run(opts) => Outcome::Ran(Box::new(runner::run(b, s, b.output.every, opts)?)),
        Job::Check => Outcome::Checked(estimate::measure(b, s, estimate::BURST)?),
    })
}

fn finish<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    b: &Built<D>,
    response: R,
    criterion: S,
    model: &str,
    what: &Job,
) -> Result<(SceneInfo, Outcome)>
where
    R::State: StateCodec,
{
    let mut s = runner::solver(b, response, criterion)?;
    let out = job(b, &mut s, what)?;
    Ok((info(b, model), out))
}

fn with_bonding<D: Dim, R: ResponseFunction<D>, C: SwitchingCriterion<D>>(
    f: &FractureConfig,
    b: &Built<D>,
    response: R,
    criterion: C,
    model: &str,
    what: &Job,
) -> Result<(SceneInfo, Outcome)>
where
    R::State: StateCodec,
{
    let mask = breakable_mask(f, &b.material_names)?;
    match &f.bonding {
        None => finish(b, response, Breakable::new(criterion, mask), model, what),
        Some(bc) => {
            let c = Bonding::new(criterion, bc.stress, bc.steps)
                .map_err(|e| anyhow::anyhow!("in [fracture.bonding]: {e}"))?;
            let c = Breakable::new(c, mask);
            finish(b, response, c, &format!("{model}, bonding"), what)
        }
    }
}

/// Which materials of the table can break, from `[fracture] materials`.
pub fn breakable_mask(f: &FractureConfig, names: &[String]) -> Result<Vec<bool>> {
    let Some(list) = &f.materials else {
        return Ok(vec![true; names.len()]);
    };
    let mut mask = vec![false; names.len()];
    for m in list {
        let Some(k) = names.iter().position(|n| n == m) else {
            bail!(
                "fracture.materials names `{m}`, which is not a [[material]] (defined: {})",
                names.join(", ")
            );
        };
        mask[k] = true;
    }
    Ok(mask)
}

/// The Mohr-Coulomb plane of a scene's `plane` key.
pub fn mc_plane(plane: Option<&str>) -> Result<Plane> {
    match plane.unwrap_or("face") {
        "face" => Ok(Plane::Face),
        "tensor" => Ok(Plane::Tensor),
        other => bail!("fracture.criterion.plane = \"{other}\"; use \"face\" or \"tensor\""),
    }
}

fn with_criterion<D: Dim, R: ResponseFunction<D>>(
    scene: &Scene,
    b: &Built<D>,
    response: R,
    model: &str,
    what: &Job,
) -> Result<(SceneInfo, Outcome)>
where
    R::State: StateCodec,
{
    let Some(f) = &scene.fracture else {
        return finish(b, response, Never, model, what);
    };
    let bad = |e: mca_core::Error| anyhow::anyhow!("in [fracture] criterion: {e}");
    match &f.criterion {
        CriterionConfig::MaxNormalStress { tensile_strength } => {
            let c = MaxNormalStress::new(*tensile_strength).map_err(bad)?;
            with_bonding(
                f,
                b,
                response,
                c,
                &format!("{model}, max-normal-stress"),
                what,
            )
        }
        CriterionConfig::MohrCoulomb {
            cohesion,
            friction_angle,
            tension_cutoff,
            plane,
        } => {
            let plane = mc_plane(plane.as_deref())?;
            let c = MohrCoulomb::new(*cohesion, *friction_angle, *tension_cutoff, plane)
                .map_err(bad)?;
            with_bonding(f, b, response, c, &format!("{model}, mohr-coulomb"), what)
        }
        CriterionConfig::DruckerPrager {
            compressive_strength,
            strength_ratio,
        } => {
            let c = DruckerPrager::new(*compressive_strength, *strength_ratio).map_err(bad)?;
            with_bonding(f, b, response, c, &format!("{model}, drucker-prager"), what)
        }
        CriterionConfig::None => with_bonding(
            f,
            b,
            response,
            Unbreakable,
            &format!("{model}, contacts only"),
            what,
        ),
    }
}

fn run_dim<D: SceneDim>(scene: &Scene, what: &Job) -> Result<(SceneInfo, Outcome)> {
    let b = build::<D>(scene)?;
    if scene.run.solver == SolverKind::Static {
        static_run::StaticSettings::from_run(&scene.run)?;
        if scene.fracture.is_some() {
            bail!(
                "run.solver = \"static\" solves linked elastic scenes only; remove [fracture] \
                 or use the explicit solver"
            );
        }
    }
    if let (SolverKind::Static, Job::Run(opts)) = (scene.run.solver, what) {
        let settings = static_run::StaticSettings::from_run(&scene.run)?;
        let steps = settings.load_steps;
        let report = static_run::run(&b, opts, &settings)?;
        let mut i = info(&b, "elastic");
        i.solver = SolverKind::Static.name().into();
        i.steps = steps;
        return Ok((i, Outcome::Ran(Box::new(report))));
    }
    // `mca check` of a static scene: the static solve timed, then the explicit burst
    // below for comparison.
    let mut static_estimate = None;
    if let (SolverKind::Static, Job::Check) = (scene.run.solver, what) {
        let settings = static_run::StaticSettings::from_run(&scene.run)?;
        static_estimate = Some(static_run::estimate(&b, &settings)?);
    }
    let (mut i, out) = if b.hardening.iter().any(Option::is_some) {
        let r = plastic_model(&b)?;
        with_criterion(scene, &b, r, "elastic-plastic", what)?
    } else {
        let r = LinearElastic::new(b.materials.clone())?;
        with_criterion(scene, &b, r, "elastic", what)?
    };
    if static_estimate.is_some() {
        i.solver = SolverKind::Static.name().into();
        i.static_estimate = static_estimate;
    }
    Ok((i, out))
}

fn dispatch(scene: &Scene, what: &Job) -> Result<(SceneInfo, Outcome)> {
    match scene.scene.dimension {
        2 => run_dim::<D2>(scene, what),
        3 => run_dim::<D3>(scene, what),
        d => bail!("scene.dimension = {d}; it must be 2 or 3"),
    }
}

/// Runs a scene.
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<(SceneInfo, RunReport)> {
    match dispatch(scene, &Job::Run(opts))? {
        (i, Outcome::Ran(r)) => Ok((i, *r)),
        (_, Outcome::Checked(_)) => unreachable!("a run job runs"),
    }
}

/// Builds a scene, sets up its solver, and times a short burst of steps.
pub fn check(scene: &Scene) -> Result<SceneInfo> {
    match dispatch(scene, &Job::Check)? {
        (mut i, Outcome::Checked(e)) => {
            i.estimate = Some(e);
            Ok(i)
        }
        (_, Outcome::Ran(_)) => unreachable!("a check job checks"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fracture(text: &str) -> Result<FractureConfig> {
        Ok(toml::from_str(text)?)
    }

    #[test]
    fn fracture_table_errors_are_clear() {
        let e = mc_plane(Some("edge")).unwrap_err().to_string();
        assert!(e.contains("\"face\" or \"tensor\""), "{e}");
        let f = fracture(
            "criterion = { kind = \"max-normal-stress\", tensile_strength = 1e6 }\n\
             materials = [\"rok\"]\n",
        )
        .unwrap();
        let e = breakable_mask(&f, &["rock".into(), "grip".into()])
            .unwrap_err()
            .to_string();
        assert!(e.contains("`rok`") && e.contains("rock, grip"), "{e}");
        let f = fracture(
            "criterion = { kind = \"max-normal-stress\", tensile_strength = 1e6 }\n\
             materials = [\"grip\"]\n",
        )
        .unwrap();
        assert_eq!(
            breakable_mask(&f, &["rock".into(), "grip".into()]).unwrap(),
            vec![false, true]
        );
        assert!(fracture("criterion = { kind = \"griffith\" }\n").is_err());
        assert!(fracture(
            "criterion = { kind = \"drucker-prager\", compressive_strength = 1e6 }\n"
        )
        .is_err());
        let e = MaxNormalStress::new(-1.0).unwrap_err().to_string();
        assert!(e.contains("tensile strength"), "{e}");
    }

    /// `[fracture]`'s friction and contact keys reach every solver built from a scene
    /// (`mca run`, `mca verify` and `mca bench` all start from `build`).
    #[test]
    fn build_applies_fracture_keys() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/notched-plate-2d.toml"
        );
        let mut scene: Scene = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let f = scene.fracture.as_mut().unwrap();
        f.new_contacts = true;
        f.contact_skin = Some(0.4);
        let b = build::<D2>(&scene).unwrap();
        assert_eq!(b.config.friction.static_coefficient, 0.5);
        assert_eq!(b.config.friction.kinetic_coefficient, 0.4);
        assert!(b.config.new_contacts.enabled);
        assert_eq!(b.config.new_contacts.skin, 0.4);
        scene.fracture.as_mut().unwrap().contact_skin = Some(-1.0);
        let e = build::<D2>(&scene).err().unwrap().to_string();
        assert!(e.contains("fracture.contact_skin = -1"), "{e}");
    }
}
