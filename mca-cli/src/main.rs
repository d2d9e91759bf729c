//! `mca`: the Movable Cellular Automata command-line program.

mod atomic;
mod build;
mod checkpoint;
mod estimate;
mod output;
mod registry;
mod runner;
mod scene;
mod scene_file;
mod series;
mod state_codec;
mod static_run;
mod suggest;
mod verify;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

/// Movable Cellular Automata: elastic-plastic deformation and fracture of solids.
#[derive(Parser)]
#[command(name = "mca", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene and write its outputs.
    Run {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Output folder (default: out/<scene name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar or log lines.
        #[arg(long)]
        quiet: bool,
        /// Log line interval in steps (when stderr is not a terminal).
        #[arg(long)]
        log_every: Option<u64>,
    },
    /// Validate a scene and print its counts and time step without running it.
    Check {
        /// Scene file (TOML).
        scene: PathBuf,
    },
    /// Run the verification suite against analytic solutions.
    Verify {
        /// Small sizes that fit CI.
        #[arg(long)]
        quick: bool,
        /// Write the results as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Only cases whose name contains this.
        #[arg(long)]
        filter: Option<String>,
        /// Write each case's scene file into this folder instead of running.
        #[arg(long)]
        dump_scenes: Option<PathBuf>,
    },
}

fn read_scene(path: &Path) -> Result<scene::Scene> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read scene file {}", path.display()))?;
    toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e))
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = dispatch(cli.command) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn dispatch(cmd: Command) -> Result<()> {
    match cmd {
        Command::Run {
            scene,
            out,
            quiet,
            log_every,
        } => {
            let sc = read_scene(&scene)?;
            let out = out.unwrap_or_else(|| {
                PathBuf::from("out").join(
                    scene
                        .file_stem()
                        .map(|s| s.to_string_lossy().to_string())
                        .unwrap_or_default(),
                )
            });
            let opts = runner::RunOptions {
                out: Some(out.clone()),
                quiet,
                log_every,
                ..Default::default()
            };
            let (info, report) = registry::run(&sc, &opts)?;
            let summary = serde_json::json!({
                "scene": sc,
                "info": info,
                "steps": report.steps,
                "time_step": report.dt,
                "wall_s": report.wall_s,
                "automata": report.automata,
                "pairs": report.pairs,
                "automaton_steps_per_s": report.rate(),
                "final": report.series.columns.iter().cloned().zip(report.series.rows.last().cloned().unwrap_or_default().into_iter().map(serde_json::Value::from)).collect::<serde_json::Map<String, serde_json::Value>>(),
            });
            atomic::write(
                &out.join("summary.json"),
                serde_json::to_string_pretty(&summary)?.as_bytes(),
            )?;
            if !quiet && info.solver == "static" {
                println!(
                    "Static solution in {:.3} s for {} load steps with {} automata",
                    report.wall_s, report.steps, report.automata
                );
                println!("wrote {}", out.display());
            } else if !quiet {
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
                println!("wrote {}", out.display());
            }
            Ok(())
        }
        Command::Check { scene } => {
            let sc = read_scene(&scene)?;
            let info = registry::check(&sc)?;
            println!("{}", serde_json::to_string_pretty(&info)?);
            Ok(())
        }
        Command::Verify {
            quick,
            json,
            filter,
            dump_scenes,
        } => match dump_scenes {
            Some(dir) => verify::dump_scenes(quick, &dir),
            None => verify::main(quick, json.as_deref(), filter.as_deref()),
        },
    }
}
