//! The one place where a scene's choices become a monomorphised solver: dimension ×
//! response function × switching criterion. One dynamic choice per run, none per pair.

use crate::build::{build, Built, SceneDim};
use crate::runner::{self, RunOptions, RunReport};
use crate::scene::Scene;
use anyhow::{bail, Result};
use mca_core::math::{D2, D3};
use mca_core::switching::Never;
use mca_models::plastic::{PerfectlyPlastic, PlasticMaterial, VonMisesWilkins};
use mca_models::LinearElastic;

/// Counts and estimates of a scene, for `mca check` and the run summary.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SceneInfo {
    /// `3d`, `2d-plane-strain` or `2d-plane-stress`.
    pub dimension: String,
    /// Lattice name.
    pub lattice: String,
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
    /// Groups and their sizes.
    pub groups: Vec<(String, usize)>,
}

fn info<D: mca_core::math::Dim>(b: &Built<D>) -> SceneInfo {
    SceneInfo {
        dimension: b.config.mode.name().into(),
        lattice: b.packing.lattice.clone(),
        automata: b.packing.len(),
        pairs: b.packing.pairs.len(),
        time_step: b.config.dt,
        stable_time_step: b.stable_dt,
        steps: b.steps,
        groups: b
            .groups
            .iter()
            .map(|g| (g.name.clone(), g.members.len()))
            .collect(),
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

fn run_dim<D: SceneDim>(
    scene: &Scene,
    opts: &RunOptions,
    dry: bool,
) -> Result<(SceneInfo, Option<RunReport>)> {
    let b = build::<D>(scene)?;
    let every = scene.output.every;
    let report = if b.hardening.iter().any(Option::is_some) {
        let mut s = runner::solver(&b, plastic_model(&b)?, Never)?;
        (!dry)
            .then(|| runner::run(&b, &mut s, every, opts))
            .transpose()?
    } else {
        let mut s = runner::solver(&b, LinearElastic::new(b.materials.clone())?, Never)?;
        (!dry)
            .then(|| runner::run(&b, &mut s, every, opts))
            .transpose()?
    };
    Ok((info(&b), report))
}

/// Runs a scene.
pub fn run(scene: &Scene, opts: &RunOptions) -> Result<(SceneInfo, RunReport)> {
    match scene.scene.dimension {
        2 => run_dim::<D2>(scene, opts, false),
        3 => run_dim::<D3>(scene, opts, false),
        d => bail!("scene.dimension = {d}; it must be 2 or 3"),
    }
    .map(|(i, r)| (i, r.expect("a run that is not dry reports")))
}

/// Builds a scene and sets up its solver without running it.
pub fn check(scene: &Scene) -> Result<SceneInfo> {
    match scene.scene.dimension {
        2 => run_dim::<D2>(scene, &RunOptions::default(), true).map(|r| r.0),
        3 => run_dim::<D3>(scene, &RunOptions::default(), true).map(|r| r.0),
        d => bail!("scene.dimension = {d}; it must be 2 or 3"),
    }
}
