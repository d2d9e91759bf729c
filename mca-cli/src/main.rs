//! `mca`: the Movable Cellular Automata command-line program.

mod atomic;
mod bench;
mod build;
mod checkpoint;
mod estimate;
mod huge_pages;
mod output;
mod registry;
mod runner;
mod scene;
mod scene_file;
mod series;
mod starter;
mod state_codec;
mod static_run;
mod suggest;
mod summary;
mod verify;
mod work_precision;

use anyhow::Result;
use clap::{Parser, Subcommand};
use std::path::{Path, PathBuf};

/// Large arrays on huge pages where the kernel offers them ([`huge_pages`]).
#[global_allocator]
static ALLOCATOR: huge_pages::HugePages = huge_pages::HugePages;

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
        /// Output folder (default: out/<scene file name without .toml>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// No progress bar or log lines.
        #[arg(long)]
        quiet: bool,
        /// Log line interval in steps (when stderr is not a terminal).
        #[arg(long)]
        log_every: Option<u64>,
        /// Write a checkpoint into <out>/checkpoints every this many steps and at the end.
        #[arg(long, default_value_t = 0)]
        checkpoint_every: u64,
        /// Continue from a checkpoint file (or the latest one in a folder).
        #[arg(long)]
        restart: Option<PathBuf>,
        /// Stop at this step instead of the scene's last (continue later with --restart).
        #[arg(long)]
        stop_at: Option<u64>,
        /// Worker threads (overrides `[run] threads` and `RAYON_NUM_THREADS`).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Validate a scene and print its counts, memory, time step and run-time estimate.
    Check {
        /// Scene file (TOML).
        scene: PathBuf,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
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
        /// Write a plot per case (measured curve against the analytic line) here.
        #[arg(long)]
        plots: Option<PathBuf>,
        /// Run the numerical stability stress tests instead (time step sweep, extreme
        /// Poisson ratios, modulus contrast, large rigid rotations, impact); `--filter`
        /// picks cases by name.
        #[arg(long)]
        stability: bool,
    },
    /// Write a starter scene.
    New {
        /// What the scene does.
        #[arg(value_enum)]
        kind: starter::Kind,
        /// Scene file to write (default: <kind>.toml; an existing file is not overwritten).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Measure step throughput (automaton-steps/s), memory per automaton and the time
    /// per phase on benchmark specimens.
    Bench {
        /// Sizes up to 1e5 automata and fewer steps.
        #[arg(long)]
        quick: bool,
        /// Write the results as JSON to this file (no file, or `-`: to standard output).
        #[arg(long, num_args = 0..=1, default_missing_value = "-")]
        json: Option<PathBuf>,
        /// Worker threads (default: 1, then 2 when the machine has two).
        #[arg(long)]
        threads: Option<usize>,
        /// Only runs whose `model/dimension/target size` contains this (e.g. `elastic/3d`).
        #[arg(long)]
        filter: Option<String>,
        /// Repeat every run this many times, the runs of one round in turn, and report
        /// the one of median wall time (for shared, noisy machines).
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        repeat: u32,
        /// Instead of the throughput runs: error in E and nu against wall time of the
        /// uniaxial elastic test at several resolutions and two time steps (CSV and
        /// plot into `--out`; one thread unless `--threads`).
        #[arg(long, conflicts_with_all = ["json", "filter", "repeat"])]
        work_precision: bool,
        /// Output folder of `--work-precision`.
        #[arg(long, default_value = "work-precision", requires = "work_precision")]
        out: PathBuf,
        /// A peer CSV (`bench/peers/lammps_work_precision.py`) to draw and compare.
        #[arg(long, requires = "work_precision")]
        peer: Option<PathBuf>,
        /// Redraw and compare from `--out`'s `work_precision.csv` instead of running.
        #[arg(long, requires = "work_precision")]
        replot: bool,
    },
}

fn read_scene(path: &Path) -> Result<(scene::Scene, scene_file::SceneSource)> {
    scene_file::read(path)
}

fn main() {
    restore_sigpipe();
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
            checkpoint_every,
            restart,
            stop_at,
            threads,
        } => {
            let (sc, src) = read_scene(&scene)?;
            let threads = threads.or(sc.run.threads);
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
                checkpoint_every,
                restart,
                stop_at,
            };
            // The run steps from a worker of its pool (default size: RAYON_NUM_THREADS,
            // else the cores), so the parallel passes allocate nothing per step.
            let (info, report) = rayon::ThreadPoolBuilder::new()
                .num_threads(threads.unwrap_or(0))
                .build()?
                .install(|| registry::run(&sc, &opts))
                .map_err(|e| src.annotate(e))?;
            summary::write(&out, &sc, &info, &report)?;
            if !quiet {
                summary::print(&out, &info, &report);
            }
            Ok(())
        }
        Command::Check { scene, json } => {
            let (sc, src) = read_scene(&scene)?;
            let info = registry::check(&sc).map_err(|e| src.annotate(e))?;
            if json {
                println!("{}", serde_json::to_string_pretty(&info)?);
            } else {
                summary::print_check(&scene, &info);
            }
            Ok(())
        }
        Command::Verify {
            quick,
            json,
            filter,
            dump_scenes,
            plots,
            stability,
        } => match dump_scenes {
            _ if stability => verify::stability::main(quick, filter.as_deref()),
            Some(dir) => verify::dump_scenes(quick, filter.as_deref(), &dir),
            None => verify::main(quick, json.as_deref(), filter.as_deref(), plots.as_deref()),
        },
        Command::New { kind, out } => starter::write(kind, out.as_deref()),
        Command::Bench {
            quick,
            threads,
            work_precision: true,
            out,
            peer,
            replot,
            ..
        } => work_precision::main(
            quick,
            &out,
            peer.as_deref(),
            threads.unwrap_or(1).max(1),
            replot,
        ),
        Command::Bench {
            quick,
            json,
            threads,
            filter,
            repeat,
            ..
        } => bench::main(
            quick,
            json.as_deref(),
            threads,
            filter.as_deref(),
            repeat as usize,
        ),
    }
}

/// Ends the program quietly when its output pipe closes (`mca check s.toml | head`), as
/// command-line tools do, instead of failing on the next print.
fn restore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: sets the default disposition of one signal before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
