//! `solver = "static"`: the load-stepped quasi-static solution of an elastic scene by
//! one sparse factorization of the linearised MCA system (`mca_core::implicit`).
//!
//! The scene is read as for the explicit solver. A prescribed velocity component
//! becomes a prescribed displacement, its time integral from 0 (so the explicit ramp
//! tables give the same final displacement); a load is taken at the load step's time.
//! Load step `k` of `load_steps` sits at `t_k = k T / load_steps`, `T` the run's
//! duration. Every load step writes one series row with the columns of the explicit
//! run, filled from the static state (kinetic energy and momentum 0, pair work =
//! external work = the stored elastic energy, pivot sweeps 0), and frames as the
//! explicit run writes them. Rigid-body modes the boundary conditions leave free (the
//! lateral translations of a tension test) are held by statically determinate supports
//! at the centroid automaton (see `StaticProblem::new`); their reaction is checked to be
//! negligible.

use crate::build::{Built, SceneDim};
use crate::output::{loading_curve, FrameOutput};
use crate::runner::{self, RunOptions, RunReport};
use crate::scene::{LinearSolverKind, PreconditionerKind, RunConfig};
use crate::series::{self, Series};
use anyhow::{bail, Context, Result};
use mca_core::implicit::{
    Constraint, FactorKind, IterativeOptions, IterativeTimes, LanczosOptions, LinearModel,
    LinearSolver, Load, Preconditioner, StaticProblem, StaticSolution,
};
use mca_core::math::{Dim, Real, VectorSpace};
use mca_core::response::ResponseFunction;
use mca_core::solver::{Profile, Solver};
use mca_core::switching::SwitchingCriterion;
use mca_models::LinearElastic;
use serde::Serialize;
use std::io::Write;
use std::time::Instant;

/// Default number of load steps.
pub const LOAD_STEPS: u64 = 10;

/// The `[run]` settings of a static run.
#[derive(Clone, Copy, Debug)]
pub struct StaticSettings {
    /// Load steps.
    pub load_steps: u64,
    /// Linear solver (`Auto` resolved per scene by size and dimension).
    pub linear_solver: LinearSolver,
}

impl StaticSettings {
    /// From the `[run]` table; bad values are errors naming the key.
    pub fn from_run(run: &RunConfig) -> Result<Self> {
        let load_steps = run.load_steps.unwrap_or(LOAD_STEPS);
        if load_steps == 0 {
            bail!("run.load_steps = 0; it must be at least 1");
        }
        let mut o = IterativeOptions::default();
        if let Some(t) = run.linear_tolerance {
            if !(t > 0.0 && t < 1.0) {
                bail!("run.linear_tolerance = {t}; it must be in (0, 1) (a relative residual)");
            }
            o.tolerance = t;
        }
        if let Some(m) = run.linear_max_iterations {
            if m == 0 {
                bail!("run.linear_max_iterations = 0; it must be at least 1");
            }
            o.max_iterations = m;
        }
        o.preconditioner = match run.preconditioner.unwrap_or_default() {
            PreconditionerKind::Amg => Preconditioner::Amg,
            PreconditionerKind::BlockJacobi => Preconditioner::BlockJacobi,
        };
        let linear_solver = match run.linear_solver.unwrap_or_default() {
            LinearSolverKind::Auto => LinearSolver::Auto(o),
            LinearSolverKind::Direct => LinearSolver::Direct(FactorKind::Auto),
            LinearSolverKind::Iterative => LinearSolver::Iterative(o),
        };
        Ok(StaticSettings {
            load_steps,
            linear_solver,
        })
    }
}

/// `integral_0^t p(s) ds` of a velocity profile, m (exact for the piecewise-linear
/// tables, which hold their first value before the first point and their last after the
/// last).
pub fn displacement(p: &Profile, t: Real) -> Real {
    match p {
        Profile::Constant(v) => v * t,
        Profile::Table(pts) => {
            if t <= 0.0 {
                return 0.0;
            }
            // The profile is linear between breakpoints: two-point Gauss-like rule at
            // the quarter points is exact on each piece, and never evaluates a jump.
            let mut cuts: Vec<Real> = vec![0.0];
            cuts.extend(pts.iter().map(|q| q[0]).filter(|&s| s > 0.0 && s < t));
            cuts.push(t);
            cuts.windows(2)
                .map(|w| {
                    let h = w[1] - w[0];
                    if h <= 0.0 {
                        0.0
                    } else {
                        0.5 * h * (p.at(w[0] + 0.25 * h) + p.at(w[0] + 0.75 * h))
                    }
                })
                .sum()
        }
    }
}

/// The constraints (prescribed displacements at time `t`) of the velocity conditions.
fn constraints<D: Dim>(built: &Built<D>, t: Real) -> Vec<Constraint> {
    let nr = D::AngVector::len();
    built
        .velocity_bcs
        .iter()
        .map(|bc| Constraint {
            name: bc.name.clone(),
            group: bc.group.clone(),
            displacement: bc
                .components
                .iter()
                .map(|c| c.as_ref().map(|p| displacement(p, t)))
                .collect(),
            rotation: if bc.fix_rotation {
                vec![Some(0.0); nr]
            } else {
                Vec::new()
            },
        })
        .collect()
}

/// The loads of the force conditions at time `t`.
fn loads<D: Dim>(built: &Built<D>, t: Real) -> Vec<Load> {
    built
        .force_bcs
        .iter()
        .map(|bc| Load {
            name: bc.name.clone(),
            group: bc.group.clone(),
            force: bc
                .components
                .iter()
                .map(|c| c.as_ref().map(|p| p.at(t)))
                .collect(),
        })
        .collect()
}

/// Writes a static solution into an explicit solver's state, so the series, frames and
/// measures of the explicit run apply unchanged.
fn fill<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    s: &mut Solver<D, R, S>,
    sol: &StaticSolution<D>,
    loads: &[Load],
    step: u64,
    time: Real,
) {
    let nd = D::N + D::AngVector::len();
    let a = &mut s.automata;
    for i in 0..a.owned {
        a.pos[i] = a.ref_pos[i] + sol.displacement[i];
        a.vel[i] = D::Vector::zero();
        a.angvel[i] = D::AngVector::zero();
        let mut f = D::Vector::zero();
        let mut t = D::AngVector::zero();
        for k in 0..D::N {
            f.set(k, sol.internal[i * nd + k]);
        }
        for k in 0..nd - D::N {
            t.set(k, sol.internal[i * nd + D::N + k]);
        }
        a.force[i] = f;
        a.torque[i] = t;
    }
    for l in loads {
        let share = 1.0 / l.group.len() as Real;
        for &g in &l.group {
            let f = &mut a.force[g as usize];
            for (k, v) in l.force.iter().enumerate() {
                if let Some(v) = v {
                    let cur = f.get(k);
                    f.set(k, cur + v * share);
                }
            }
        }
    }
    let p = &mut s.pairs;
    for k in 0..p.len() {
        let [i, j] = p.ij[k];
        let d = a.pos[j as usize] - a.pos[i as usize];
        let r = d.norm();
        p.dist[k] = r;
        p.normal[k] = d * (1.0 / r);
        p.sigma[k] = sol.pairs.sigma[k];
        p.tau[k] = sol.pairs.tau[k];
        p.couple[k] = sol.pairs.couple[k];
    }
    s.reactions.clone_from(&sol.reactions);
    s.energy.pair_work = sol.energy;
    s.energy.external = sol.energy;
    s.step = step;
    s.time = time;
    s.last_sweeps = 0;
    s.set_stresses(
        &sol.stresses.stress,
        &sol.stresses.skew,
        &sol.stresses.pivot,
    );
}

/// The linearised model of an elastic scene (plastic scenes are refused).
fn linear_model<D: SceneDim>(built: &Built<D>) -> Result<LinearModel<D>> {
    if built.hardening.iter().any(Option::is_some) {
        bail!(
            "solver = \"static\" solves elastic scenes only: this scene has a plastic \
             material (yield_stress), which needs Newton iterations with the consistent \
             tangent, not implemented yet; use solver = \"explicit\""
        );
    }
    Ok(LinearModel::new(
        &built.packing,
        &built.materials,
        built.config.mode,
        built.config.couple_factors,
    )?)
}

/// The static problem of a scene: the prescribed components of its velocity conditions,
/// automatic supports for the rigid-body modes they leave free, one factorization or
/// preconditioner for every load step.
fn static_problem<'m, D: SceneDim>(
    built: &Built<D>,
    model: &'m LinearModel<D>,
    settings: &StaticSettings,
) -> Result<StaticProblem<'m, D>> {
    let duration = built.steps as Real * built.config.dt;
    StaticProblem::new(
        model,
        &constraints(built, duration),
        settings.linear_solver,
        true,
    )
    .context("cannot set up the static problem")
}

/// Scenes up to this many automata get the stable time step from the static matrix in
/// `mca check` (restarted Lanczos with a factorization of the pivot block: seconds at
/// 10^4 automata, minutes at 10^5).
pub const CHECK_CRITICAL_LIMIT: usize = 20_000;

/// What `mca check` measures of a static scene: the set-up and the first two load steps
/// of the static solve, timed, and the whole run extrapolated from them.
#[derive(Clone, Debug, Serialize)]
pub struct StaticEstimate {
    /// Linear solver (`LDLT`, `LU`, `PCG+AMG`, `PCG+block-Jacobi`).
    pub linear_solver: String,
    /// Unknowns of the reduced system.
    pub unknowns: usize,
    /// Stored entries of the reduced system.
    pub nonzeros: usize,
    /// Load steps of the run.
    pub load_steps: u64,
    /// Model, assembly, reduction and factorization or preconditioner set-up, s (wall).
    pub setup_s: f64,
    /// First load step, s (wall).
    pub first_step_s: f64,
    /// Conjugate-gradient iterations of the first load step (0 for a direct solve).
    pub first_step_iterations: usize,
    /// Second load step, s (wall; none with one load step).
    pub later_step_s: Option<f64>,
    /// Estimated wall time of the static run: set-up, first load step and the others at
    /// the second's time (outputs not included), s.
    pub run_wall_s: f64,
    /// `2 / omega_max` of `M^-1/2 K M^-1/2`, the stable time step of the explicit solver
    /// from the same matrix, s (scenes up to [`CHECK_CRITICAL_LIMIT`] automata).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critical_time_step: Option<f64>,
}

/// Times the set-up and the first two load steps of a static scene (`mca check`).
pub fn estimate<D: SceneDim>(
    built: &Built<D>,
    settings: &StaticSettings,
) -> Result<StaticEstimate> {
    let start = Instant::now();
    let model = linear_model(built)?;
    let problem = static_problem(built, &model, settings)?;
    let setup_s = start.elapsed().as_secs_f64();
    let duration = built.steps as Real * built.config.dt;
    let steps = settings.load_steps;
    let at = |k: u64| duration * k as Real / steps as Real;
    let t0 = Instant::now();
    let first = problem.solve(&constraints(built, at(1)), &loads(built, at(1)))?;
    let first_step_s = t0.elapsed().as_secs_f64();
    let later_step_s = if steps >= 2 {
        let t1 = Instant::now();
        problem.solve(&constraints(built, at(2)), &loads(built, at(2)))?;
        Some(t1.elapsed().as_secs_f64())
    } else {
        None
    };
    let (unknowns, nonzeros) = problem.size();
    let linear_solver = problem.method().to_string();
    drop(problem);
    let critical_time_step = if model.len() <= CHECK_CRITICAL_LIMIT {
        Some(
            model
                .critical_time_step(&LanczosOptions::default())?
                .dt_crit,
        )
    } else {
        None
    };
    Ok(StaticEstimate {
        linear_solver,
        unknowns,
        nonzeros,
        load_steps: steps,
        setup_s,
        first_step_s,
        first_step_iterations: first.report.iterations,
        later_step_s,
        run_wall_s: setup_s
            + first_step_s
            + later_step_s.unwrap_or(0.0) * (steps.saturating_sub(1)) as f64,
        critical_time_step,
    })
}

/// Runs an elastic scene with the static solver.
pub fn run<D: SceneDim>(
    built: &Built<D>,
    opts: &RunOptions,
    settings: &StaticSettings,
) -> Result<RunReport> {
    let load_steps = settings.load_steps;
    if opts.restart.is_some() || opts.checkpoint_every > 0 {
        bail!("solver = \"static\" writes no checkpoints and cannot restart from one");
    }
    let start = Instant::now();
    let model = linear_model(built)?;
    let model_s = start.elapsed().as_secs_f64();
    let duration = built.steps as Real * built.config.dt;
    let problem = static_problem(built, &model, settings)?;
    let t_state = Instant::now();
    let mut solver = runner::solver(
        built,
        LinearElastic::new(built.materials.clone())?,
        mca_core::switching::Never,
    )?;
    let state_s = t_state.elapsed().as_secs_f64();
    let columns = series::columns(built);
    let mut rows = Vec::new();
    let mut csv = match &opts.out {
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            let path = dir.join("series.csv");
            let mut text = columns.join(",");
            text.push('\n');
            crate::atomic::write(&path, text.as_bytes())?;
            Some(
                std::fs::OpenOptions::new()
                    .append(true)
                    .open(&path)
                    .with_context(|| format!("cannot open {}", path.display()))?,
            )
        }
        None => None,
    };
    let mut frames = match &opts.out {
        Some(dir) => Some(FrameOutput::new(
            dir,
            &built.output,
            built.packing.spacing,
            &built.material_names,
            None,
        )?),
        None => None,
    };
    let mut row = Vec::new();
    let mut output_s = 0.0;
    let mut record = |s: &Solver<D, LinearElastic, mca_core::switching::Never>,
                      rows: &mut Vec<Vec<Real>>|
     -> Result<()> {
        series::row(built, s, &mut row);
        if let Some(f) = csv.as_mut() {
            let line: Vec<String> = row.iter().map(|v| format!("{v:.10e}")).collect();
            f.write_all(format!("{}\n", line.join(",")).as_bytes())?;
        }
        rows.push(row.clone());
        Ok(())
    };
    record(&solver, &mut rows)?;
    if let Some(f) = frames.as_mut() {
        f.write(&solver, false)?;
    }
    let mut last_report = None;
    let mut worst_support: Real = 0.0;
    let mut reaction_scale: Real = 0.0;
    let (mut first_step_s, mut steps_s) = (0.0, 0.0);
    let mut first_times = IterativeTimes::default();
    let (mut first_iterations, mut first_inner) = (0, 0);
    for k in 1..=load_steps {
        let t = duration * k as Real / load_steps as Real;
        let ld = loads(built, t);
        let t_step = Instant::now();
        let sol = problem.solve(&constraints(built, t), &ld)?;
        let step_s = t_step.elapsed().as_secs_f64();
        steps_s += step_s;
        if k == 1 {
            first_step_s = step_s;
            first_times = sol.report.iterative_times;
            first_iterations = sol.report.iterations;
            first_inner = sol.report.inner_iterations;
        }
        worst_support = worst_support.max(sol.support_reaction);
        for r in &sol.reactions {
            reaction_scale = reaction_scale.max(r.norm());
        }
        for l in &ld {
            for v in l.force.iter().flatten() {
                reaction_scale = reaction_scale.max(v.abs());
            }
        }
        fill(&mut solver, &sol, &ld, k, t);
        last_report = Some(sol.report.clone());
        let last = k == load_steps;
        record(&solver, &mut rows)?;
        if let Some(f) = frames.as_mut() {
            if f.due(k, last) {
                let t0 = Instant::now();
                f.write(&solver, last)?;
                output_s += t0.elapsed().as_secs_f64();
            }
        }
        if !opts.quiet {
            println!(
                "load step {k:>4}/{load_steps}  t = {t:.4e} s  stored energy {:.6e} J  \
                 residual {:.1e}  iterations {}",
                sol.energy, sol.report.residual, sol.report.iterations
            );
        }
    }
    if worst_support > 1e-8 * reaction_scale.max(Real::MIN_POSITIVE) {
        bail!(
            "the loads are not self-equilibrated: the supports added to hold the free \
             rigid-body modes carry {worst_support:.3e} (reactions up to \
             {reaction_scale:.3e}); hold the specimen with boundary conditions"
        );
    }
    let wall_s = start.elapsed().as_secs_f64();
    if !opts.quiet {
        println!(
            "static solve: {} unknowns, {} nonzeros, {} linear solver, {} automatic supports",
            problem.total_unknowns(),
            problem.size().1,
            problem.method(),
            problem.supports().len()
        );
        if let Some(r) = last_report {
            let (setup, its) = if r.method.starts_with("PCG") {
                (
                    "preconditioner set-up",
                    format!(
                        ", last load step {} iterations ({} inner)",
                        r.iterations, r.inner_iterations
                    ),
                )
            } else {
                ("factorization", String::new())
            };
            println!(
                "  assembly {:.3} s, {setup} {:.3} s, one load step {:.3} s{its}, \
                 residual {:.1e}; total {:.3} s",
                r.assemble_seconds,
                r.factor_seconds,
                r.solve_seconds,
                r.residual,
                start.elapsed().as_secs_f64()
            );
            println!(
                "  phases: model {model_s:.3} s, assembly {:.3} s, reduced system {:.3} s, \
                 {setup} {:.3} s, solver state {state_s:.3} s, load steps {steps_s:.3} s \
                 (first {first_step_s:.3} s), frames {output_s:.3} s",
                r.assemble_seconds,
                r.reduce_seconds,
                r.factor_seconds - r.reduce_seconds,
            );
            if r.method.starts_with("PCG") {
                let f = &first_times;
                println!(
                    "  first load step: start {:.3} s, preconditioner {:.3} s, products {:.3} s \
                     ({first_iterations} iterations, {first_inner} inner)",
                    f.start_seconds, f.precondition_seconds, f.product_seconds,
                );
            }
        }
    }
    let series = Series { columns, rows };
    let mut plots = Vec::new();
    if let (Some(dir), true) = (&opts.out, built.output.plots) {
        let title = if built.name.is_empty() {
            "mca run (static)".to_string()
        } else {
            format!("{} (static)", built.name)
        };
        plots = loading_curve::write(&dir.join("plots"), built, &series, &title)?;
    }
    Ok(RunReport {
        series,
        wall_s,
        steps: load_steps,
        first_step: 0,
        automata: built.packing.len(),
        pairs: built.packing.pairs.len(),
        dt: duration / load_steps as Real,
        timers: Default::default(),
        output_s,
        frames: frames.map_or(0, |f| f.written),
        checkpoints: Vec::new(),
        restarted_from: None,
        plots,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn displacement_integrates_tables() {
        assert_eq!(displacement(&Profile::Constant(2.0), 3.0), 6.0);
        // Ramp 0 -> 2 over [0, 1], hold 2, then 0 from t = 3.
        let p = Profile::Table(vec![[0.0, 0.0], [1.0, 2.0], [3.0, 2.0], [3.0, 0.0]]);
        assert!((displacement(&p, 0.5) - 0.25).abs() < 1e-15);
        assert!((displacement(&p, 1.0) - 1.0).abs() < 1e-15);
        assert!((displacement(&p, 2.0) - 3.0).abs() < 1e-15);
        assert!((displacement(&p, 5.0) - 5.0).abs() < 1e-15);
        // Constant before the first point.
        let q = Profile::Table(vec![[1.0, 1.0], [2.0, 3.0]]);
        assert!((displacement(&q, 1.0) - 1.0).abs() < 1e-15);
        assert!((displacement(&q, 2.0) - 3.0).abs() < 1e-15);
        assert!((displacement(&q, 4.0) - 9.0).abs() < 1e-15);
    }

    /// Midpoint-rule integration of the profile's `at` agrees with the exact integral.
    #[test]
    fn displacement_matches_quadrature() {
        let p = Profile::Table(vec![[0.0, 0.0], [0.3, 1.0], [0.7, -0.5], [1.0, 0.2]]);
        let n = 100_000;
        for t in [0.1, 0.5, 0.99, 1.5] {
            let h = t / n as Real;
            let q: Real = (0..n).map(|i| p.at((i as Real + 0.5) * h) * h).sum();
            assert!((displacement(&p, t) - q).abs() < 1e-9, "t = {t}");
        }
    }
}
