//! The run loop: step the solver, record the series, report progress, write outputs.

use crate::build::Built;
use crate::series::{self, Series};
use anyhow::{Context, Result};
use mca_core::math::{Dim, Real};
use mca_core::response::ResponseFunction;
use mca_core::solver::{Solver, Timers};
use mca_core::switching::SwitchingCriterion;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::Instant;

/// How a run reports and where it writes.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Output folder (none: keep everything in memory).
    pub out: Option<PathBuf>,
    /// No progress bar and no log lines.
    pub quiet: bool,
    /// Log line interval in steps when there is no terminal (default: about 20 lines).
    pub log_every: Option<u64>,
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct RunReport {
    /// The recorded series.
    pub series: Series,
    /// Wall time of the step loop, s.
    pub wall_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// Automata.
    pub automata: usize,
    /// Pairs.
    pub pairs: usize,
    /// Time step, s.
    pub dt: Real,
    /// Phase timers.
    pub timers: Timers,
}

impl RunReport {
    /// Automaton-steps per second of the step loop.
    pub fn rate(&self) -> f64 {
        self.automata as f64 * self.steps as f64 / self.wall_s.max(1e-12)
    }
}

/// Sets up the solver of a built scene.
pub fn solver<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    built: &Built<D>,
    response: R,
    criterion: S,
) -> Result<Solver<D, R, S>> {
    let mut s = Solver::new(&built.packing, response, criterion, built.config)?;
    for bc in &built.velocity_bcs {
        s.add_velocity_bc(bc.clone())?;
    }
    for bc in &built.force_bcs {
        s.add_force_bc(bc.clone())?;
    }
    Ok(s)
}

/// Runs a built scene to the end, recording a series row every `every` steps.
pub fn run<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    built: &Built<D>,
    solver: &mut Solver<D, R, S>,
    every: u64,
    opts: &RunOptions,
) -> Result<RunReport> {
    let columns = series::columns(built);
    let mut csv = match &opts.out {
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            let path = dir.join("series.csv");
            let f = std::fs::File::create(&path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            let mut w = std::io::BufWriter::new(f);
            writeln!(w, "{}", columns.join(","))?;
            Some(w)
        }
        None => None,
    };
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut record = |s: &Solver<D, R, S>, rows: &mut Vec<Vec<Real>>| -> Result<()> {
        series::row(built, s, &mut row);
        if let Some(w) = csv.as_mut() {
            let line: Vec<String> = row.iter().map(|v| format!("{v:.10e}")).collect();
            writeln!(w, "{}", line.join(","))?;
            w.flush()?;
        }
        rows.push(row.clone());
        Ok(())
    };
    record(solver, &mut rows)?;
    let total = built.steps;
    let terminal = std::io::stderr().is_terminal() && !opts.quiet;
    let bar = if terminal {
        let b = indicatif::ProgressBar::new(total);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos}/{len} steps  t = {msg}  eta {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        Some(b)
    } else {
        None
    };
    let log_every = opts.log_every.unwrap_or((total / 20).max(1));
    let n_auto = solver.automata.owned;
    if !opts.quiet && !terminal {
        println!(
            "{:>10} {:>12} {:>14} {:>14} {:>12}",
            "step", "time_s", "kinetic_J", "balance_J", "aut_steps/s"
        );
    }
    let start = Instant::now();
    let every = every.max(1);
    for k in 1..=total {
        if let Err(e) = solver.advance() {
            // Keep what was written, then report.
            record(solver, &mut rows).ok();
            return Err(e).with_context(|| "the run stopped; the series up to this step was kept");
        }
        if k % every == 0 || k == total {
            record(solver, &mut rows)?;
        }
        if let Some(b) = &bar {
            if k % 64 == 0 || k == total {
                b.set_position(k);
                b.set_message(format!("{:.3e} s", solver.time));
            }
        } else if !opts.quiet && (k % log_every == 0 || k == total) {
            let rate = n_auto as f64 * k as f64 / start.elapsed().as_secs_f64().max(1e-12);
            println!(
                "{:>10} {:>12.5e} {:>14.6e} {:>14.6e} {:>12.3e}",
                k,
                solver.time,
                solver.kinetic_energy(),
                solver.energy_balance(),
                rate
            );
        }
    }
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    solver.check_finite()?;
    let wall_s = start.elapsed().as_secs_f64();
    Ok(RunReport {
        series: Series { columns, rows },
        wall_s,
        steps: total,
        automata: n_auto,
        pairs: solver.pairs.len(),
        dt: solver.config.dt,
        timers: solver.timers,
    })
}
