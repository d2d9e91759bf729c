//! What `mca run` and `mca check` report: `summary.json`, the LAMMPS-like timing table,
//! and the check table.

use crate::atomic;
use crate::estimate;
use crate::registry::SceneInfo;
use crate::runner::RunReport;
use crate::scene::Scene;
use anyhow::Result;
use mca_lattice::SurfaceReport;
use serde_json::{json, Map, Value};
use std::path::Path;

/// Writes `summary.json` into `out` (atomically).
pub fn write(out: &Path, scene: &Scene, info: &SceneInfo, report: &RunReport) -> Result<()> {
    let last: Map<String, Value> = report
        .series
        .columns
        .iter()
        .cloned()
        .zip(
            report
                .series
                .rows
                .last()
                .cloned()
                .unwrap_or_default()
                .into_iter()
                .map(Value::from),
        )
        .collect();
    let summary = json!({
        "scene": scene,
        "info": info,
        "first_step": report.first_step,
        "steps": report.steps,
        "time_step": report.dt,
        "wall_s": report.wall_s,
        "output_s": report.output_s,
        "automata": report.automata,
        "pairs": report.pairs,
        "automaton_steps_per_s": report.rate(),
        "frames": report.frames,
        "checkpoints": report.checkpoints,
        "restarted_from": report.restarted_from,
        "plots": report.plots,
        "plastic": {
            "yielding_steps": report.timers.plastic_steps,
            "passes": report.timers.plastic_passes,
            "max_passes": report.timers.max_plastic_passes,
            "unconverged_steps": report.timers.plastic_unconverged,
            "worst_residual": report.timers.plastic_worst_residual,
        },
        "final": last,
    });
    atomic::write(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)?.as_bytes(),
    )
}

/// What the surface correction did, in one line.
fn surface_line(s: &SurfaceReport) -> String {
    format!(
        "{} of {} surface automata held to their tangential frame, {} pair faces scaled \
         by {:.3}-{:.3}; largest frame residual {:.3} -> {:.3}",
        s.conditioned_automata,
        s.surface_automata,
        s.surface_pairs,
        s.lambda_min,
        s.lambda_max,
        s.residual_before,
        s.residual_after
    )
}

/// Prints the loop time, the phase timers and what was written.
pub fn print(out: &Path, info: &SceneInfo, report: &RunReport) {
    if let Some(s) = &info.surface_correction {
        println!("surface correction: {}", surface_line(s));
    }
    if info.solver == "static" {
        println!(
            "Static solution in {:.3} s for {} load steps with {} automata",
            report.wall_s, report.steps, report.automata
        );
        println!("wrote {}", out.display());
        return;
    }
    if let Some(p) = &report.restarted_from {
        println!(
            "continued from {} at step {}",
            p.display(),
            report.first_step
        );
    }
    println!(
        "Loop time of {:.3} s for {} steps with {} automata: {:.3e} automaton-steps/s",
        report.wall_s,
        report.steps,
        report.automata,
        report.rate()
    );
    let total = report.timers.total().max(1e-12);
    for (name, t) in report.timers.rows() {
        println!("  {name:<20} {t:>9.3} s {:>6.1} %", 100.0 * t / total);
    }
    println!("  {:<20} {:>9.3} s", "output", report.output_s);
    let t = &report.timers;
    if t.plastic_unconverged > 0 {
        println!(
            "warning: the plastic return stopped at `plastic_max_passes` above \
             `plastic_tolerance` in {} of {} yielding steps (largest residual {:.3e}): those \
             stresses lie off the yield surface by up to that fraction; raise \
             `plastic_max_passes` or lower the time step (a residual that stays put over \
             the passes comes from automata on free edges and corners loaded far beyond \
             yield in one step; there only a smaller time step helps)",
            t.plastic_unconverged, t.plastic_steps, t.plastic_worst_residual
        );
    }
    println!(
        "wrote {} ({} frames, {} checkpoints, {} plots)",
        out.display(),
        report.frames,
        report.checkpoints.len(),
        report.plots.len()
    );
}

/// Prints what `mca check` found, as a table.
pub fn print_check(scene: &Path, info: &SceneInfo) {
    println!("{}: ok", scene.display());
    println!("  {:<22} {}", "dimension", info.dimension);
    println!("  {:<22} {}", "lattice", info.lattice);
    println!("  {:<22} {}", "model", info.model);
    println!("  {:<22} {}", "automata", info.automata);
    println!("  {:<22} {}", "pairs", info.pairs);
    println!("  {:<22} {:.4e} s", "time step", info.time_step);
    println!(
        "  {:<22} {:.4e} s ({:.2} of it used)",
        "stable time step",
        info.stable_time_step,
        info.time_step / info.stable_time_step
    );
    println!(
        "  {:<22} {} ({:.4e} s simulated)",
        "steps", info.steps, info.duration
    );
    for (g, n) in &info.groups {
        println!("  {:<22} {n} automata", format!("group {g}"));
    }
    if let Some(s) = &info.surface_correction {
        println!("  {:<22} {}", "surface correction", surface_line(s));
    }
    if let Some(e) = &info.estimate {
        println!("  {:<22} {}", "memory", estimate::bytes(e.memory_bytes));
        println!(
            "  {:<22} {:.3e} automaton-steps/s ({} steps timed)",
            "speed", e.automaton_steps_per_s, e.burst_steps
        );
        let what = if info.static_estimate.is_some() {
            "explicit run time"
        } else {
            "estimated run time"
        };
        println!(
            "  {:<22} {} (estimate: {} steps at the burst's rate)",
            what,
            estimate::duration(e.run_wall_s),
            info.steps
        );
    }
    if let Some(s) = &info.static_estimate {
        println!(
            "  {:<22} {}: {} unknowns, {} nonzeros",
            "static solver", s.linear_solver, s.unknowns, s.nonzeros
        );
        let later = s.later_step_s.map_or(String::new(), |t| {
            format!(", later load steps {t:.3} s each")
        });
        println!(
            "  {:<22} set-up {:.3} s, first load step {:.3} s ({} iterations){later}",
            "static timing", s.setup_s, s.first_step_s, s.first_step_iterations
        );
        println!(
            "  {:<22} {} ({} load steps, outputs not included)",
            "static run time",
            estimate::duration(s.run_wall_s),
            s.load_steps
        );
        if let Some(e) = &info.estimate {
            println!(
                "  {:<22} {:.1}x faster than explicit (estimates)",
                "static / explicit",
                e.run_wall_s / s.run_wall_s.max(1e-12)
            );
        }
        if let Some(dt) = s.critical_time_step {
            println!(
                "  {:<22} {dt:.4e} s (2 / omega_max of the static matrix; explicit check {:.4e} s)",
                "critical time step", info.stable_time_step
            );
        }
    }
}
