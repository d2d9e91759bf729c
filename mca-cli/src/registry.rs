//! The one place where a scene's choices become a monomorphised solver: dimension ×
//! response function × switching criterion. One dynamic choice per run, none per pair.

use crate::build::{build, Built, SceneDim};
use crate::estimate::{self, Estimate};
use crate::runner::{self, RunOptions, RunReport};
use crate::scene::{Scene, SolverKind};
use crate::state_codec::StateCodec;
use crate::static_run;
use anyhow::{bail, Result};
use mca_core::math::{Dim, D2, D3};
use mca_core::response::ResponseFunction;
use mca_core::solver::Solver;
use mca_core::switching::{Never, SwitchingCriterion};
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
    /// Memory and run time (`mca check` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub estimate: Option<Estimate>,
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

fn run_dim<D: SceneDim>(scene: &Scene, what: &Job) -> Result<(SceneInfo, Outcome)> {
    let b = build::<D>(scene)?;
    if let (SolverKind::Static, Job::Run(opts)) = (scene.run.solver, what) {
        let steps = scene.run.load_steps.unwrap_or(static_run::LOAD_STEPS);
        let report = static_run::run(&b, opts, steps)?;
        let mut i = info(&b, "elastic");
        i.solver = SolverKind::Static.name().into();
        i.steps = steps;
        return Ok((i, Outcome::Ran(Box::new(report))));
    }
    if b.hardening.iter().any(Option::is_some) {
        let mut s = runner::solver(&b, plastic_model(&b)?, Never)?;
        let out = job(&b, &mut s, what)?;
        Ok((info(&b, "elastic-plastic"), out))
    } else {
        let mut s = runner::solver(&b, LinearElastic::new(b.materials.clone())?, Never)?;
        let out = job(&b, &mut s, what)?;
        Ok((info(&b, "elastic"), out))
    }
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
