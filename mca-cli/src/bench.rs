//! `mca bench`: step throughput of the explicit solver by model, lattice, size and
//! thread count, with the memory per automaton and where a step's time goes.
//!
//! Every run is a uniaxial tension block of aluminium (E = 70 GPa, nu = 0.3), bottom
//! face held and top face pulled at a constant speed, with the scene defaults (converged
//! mean stress, tol 1e-4). The `plastic` runs use a yield stress of 20 MPa with linear
//! hardening, so the loaded end yields within the first steps of the run; `plastic-inf`
//! runs the elastic-plastic model with a yield stress no state reaches, and shows what
//! the elastic path would pay if it ran the plastic code.

use crate::build::{build, Built, SceneDim};
use crate::registry::plastic_model;
use crate::runner;
use crate::scene::Scene;
use anyhow::{anyhow, Result};
use mca_core::math::{Dim, D2, D3};
use mca_core::response::ResponseFunction;
use mca_core::solver::{Solver, Timers};
use mca_core::switching::{Never, SwitchingCriterion};
use mca_models::fracture::MaxNormalStress;
use mca_models::LinearElastic;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Automaton size of every bench specimen, m.
const SPACING: f64 = 1e-3;
/// Tensile strength of the `fracture` runs, Pa: above the bench's load, so no pair
/// breaks and the runs time the checks, not a fragmentation.
const FRACTURE_STRENGTH: f64 = 1e9;

/// One measured run; field names are the `mca bench --json` contract.
#[derive(Clone, Debug, Serialize)]
pub struct BenchRun {
    /// `elastic`, `plastic` or `plastic-inf`.
    pub model: String,
    /// `3d`, `2d-plane-strain` (as in `mca verify`).
    pub dimension: String,
    /// Lattice name.
    pub lattice: String,
    /// Automata.
    pub automata: usize,
    /// Pairs.
    pub pairs: usize,
    /// Worker threads.
    pub threads: usize,
    /// Steps timed (after the warm-up).
    pub steps: u64,
    /// Wall time of the timed steps, s (the median of `wall_s_runs`).
    pub wall_s: f64,
    /// Times this run was made (`--repeat`); the fields are those of the run of median
    /// wall time.
    pub repeats: usize,
    /// Wall time of every repetition in the order they ran, s.
    pub wall_s_runs: Vec<f64>,
    /// Automaton-steps per second.
    pub automaton_steps_per_s: f64,
    /// Heap bytes of the solver (all automaton and pair state, incidence, scratch) per
    /// automaton, from the capacities of its arrays.
    pub bytes_per_automaton: f64,
    /// `bytes_per_automaton` by array (`Solver::heap_parts`), bytes per automaton.
    pub memory: Vec<(String, f64)>,
    /// Wall time per automaton-step, ns.
    pub ns_per_automaton_step: f64,
    /// CPU time of the process over the timed steps (all threads, user and system), s;
    /// on a shared machine `automata * steps / cpu_s` of a one-thread run is less
    /// sensitive to other jobs than the wall-clock rate.
    pub cpu_s: Option<f64>,
    /// Mean pivot sweeps per step.
    pub sweeps_per_step: f64,
    /// Steps in which some automaton yielded (the plastic corrector ran).
    pub plastic_steps: u64,
    /// Mean plastic corrector passes per yielding step (0 without yielding).
    pub plastic_passes_per_step: f64,
    /// Mean-stress scheme.
    pub mean_stress: String,
    /// Start of the pivot sweeps (`Extrapolated` or `Local`).
    pub pivot_start: String,
    /// Time per phase of the timed steps, s.
    pub phases: Vec<(String, f64)>,
}

/// The bench report.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// Machine description.
    pub machine: String,
    /// Runs in order.
    pub runs: Vec<BenchRun>,
}

/// A run to make.
#[derive(Clone, Copy, Debug)]
struct Spec {
    model: Model,
    dim: u8,
    /// Target number of automata.
    target: usize,
    threads: usize,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Model {
    Elastic,
    Plastic,
    PlasticInf,
    /// The elastic-plastic block yielding only in a band of a softer alloy along the
    /// loaded face (a twentieth of the block): the corrector's cost for a plastic zone.
    PlasticZone,
    /// Elastic with a tension cut-off above the load and the new-contact search on: the
    /// cost of switching and of the search's rebuild check on an intact block.
    Fracture,
}

impl Model {
    fn name(self) -> &'static str {
        match self {
            Model::Elastic => "elastic",
            Model::Plastic => "plastic",
            Model::PlasticInf => "plastic-inf",
            Model::PlasticZone => "plastic-zone",
            Model::Fracture => "fracture",
        }
    }
}

/// The scene of a run: a block of about `target` automata.
fn scene(spec: &Spec) -> Result<Scene> {
    let plastic = if matches!(spec.model, Model::Plastic | Model::PlasticZone) {
        "yield_stress = 20e6\nhardening = { kind = \"linear\", slope = 1e9, slope_kind = \"plastic\" }\n"
    } else {
        ""
    };
    let fracture = if spec.model == Model::Fracture {
        format!(
            "[fracture]\ncriterion = {{ kind = \"max-normal-stress\", tensile_strength = \
             {FRACTURE_STRENGTH:e} }}\nnew_contacts = true\n\n"
        )
    } else {
        String::new()
    };
    let (header, lattice, l, free) = if spec.dim == 3 {
        // FCC: sqrt(2) automata per d^3.
        let l = (spec.target as f64 / 2f64.sqrt()).cbrt().round() * SPACING;
        (
            "dimension = 3",
            "fcc",
            l,
            ["\"free\", 0.0, \"free\"", "\"free\", 1.0, \"free\""],
        )
    } else {
        // Hexagonal: 2 / sqrt(3) automata per d^2.
        let l = (spec.target as f64 * 3f64.sqrt() / 2.0).sqrt().round() * SPACING;
        (
            "dimension = 2\nmode = \"plane-strain\"",
            "hex",
            l,
            ["\"free\", 0.0", "\"free\", 1.0"],
        )
    };
    let zone = if spec.model == Model::PlasticZone {
        // The band: the top twentieth of the block (`y` is the block's second axis).
        let (lo, hi) = (
            box_corner(spec.dim, [0.0, 0.95 * l]),
            box_corner(spec.dim, [l, l]),
        );
        format!(
            "[[material]]\nname = \"soft\"\nyoung = 70e9\npoisson = 0.3\ndensity = 2700.0\n\
             yield_stress = 2e6\nhardening = {{ kind = \"linear\", slope = 1e9, slope_kind = \"plastic\" }}\n\n\
             [[region]]\nmaterial = \"soft\"\nshape = {{ type = \"box\", lo = {lo}, hi = {hi} }}\n\n"
        )
    } else {
        String::new()
    };
    let shape = format!(
        "{{ type = \"box\", lo = {}, hi = {} }}",
        box_corner(spec.dim, [0.0, 0.0]),
        box_corner(spec.dim, [l, l])
    );
    let text = format!(
        "[scene]\nname = \"bench\"\n{header}\n\n\
         [[material]]\nname = \"al\"\nyoung = 70e9\npoisson = 0.3\ndensity = 2700.0\n{plastic}\n{zone}\
         [lattice]\nkind = \"{lattice}\"\nspacing = {SPACING:e}\n\n\
         [specimen]\nshape = {shape}\n\n\
         [[group]]\nname = \"bottom\"\nside = \"y-min\"\n\n[[group]]\nname = \"top\"\nside = \"y-max\"\n\n\
         [[boundary]]\ngroup = \"bottom\"\nvelocity = [{}]\n\n\
         [[boundary]]\ngroup = \"top\"\nvelocity = [{}]\n\n\
         {fracture}[run]\nsteps = 1000\n",
        free[0], free[1]
    );
    toml::from_str(&text).map_err(|e| anyhow!("bench scene: {e}"))
}

/// A corner of a box in a bench scene, m: `[x, y]` in 2D; in 3D `z` is `x` (the blocks
/// are cubes of side `l`, from the origin).
fn box_corner(dim: u8, [x, y]: [f64; 2]) -> String {
    if dim == 3 {
        format!("[{x:e}, {y:e}, {x:e}]")
    } else {
        format!("[{x:e}, {y:e}]")
    }
}

/// Steps of a run: about `work` automaton-steps, at least 5.
fn steps_for(automata: usize, work: f64) -> u64 {
    ((work / automata as f64).round() as u64).max(5)
}

fn time<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    b: &Built<D>,
    response: R,
    criterion: S,
    spec: &Spec,
    work: f64,
) -> Result<BenchRun> {
    let mut s: Solver<D, R, S> = runner::solver(b, response, criterion)?;
    let n = s.automata.owned;
    let steps = steps_for(n, work);
    let warm = (steps / 10).clamp(2, 20);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(spec.threads)
        .build()?;
    let (wall, timers, cpu0) = pool.install(|| -> Result<(f64, Timers, Option<f64>)> {
        s.run(warm)?;
        s.timers = Timers::default();
        let cpu0 = cpu_seconds();
        let start = Instant::now();
        s.run(steps)?;
        Ok((start.elapsed().as_secs_f64(), s.timers, cpu0))
    })?;
    let cpu1 = cpu_seconds();
    let rate = n as f64 * steps as f64 / wall.max(1e-12);
    Ok(BenchRun {
        model: spec.model.name().into(),
        dimension: b.config.mode.name().into(),
        lattice: b.packing.lattice.clone(),
        automata: n,
        pairs: s.pairs.len(),
        threads: spec.threads,
        steps,
        wall_s: wall,
        repeats: 1,
        wall_s_runs: vec![wall],
        automaton_steps_per_s: rate,
        bytes_per_automaton: s.heap_bytes() as f64 / n as f64,
        memory: s
            .heap_parts()
            .into_iter()
            .map(|(k, b)| (k.to_string(), b as f64 / n as f64))
            .collect(),
        ns_per_automaton_step: 1e9 / rate,
        cpu_s: cpu0.zip(cpu1).map(|(a, b)| b - a),
        sweeps_per_step: timers.sweeps as f64 / timers.steps.max(1) as f64,
        plastic_steps: timers.plastic_steps,
        plastic_passes_per_step: timers.plastic_passes as f64 / timers.plastic_steps.max(1) as f64,
        mean_stress: format!("{:?}", s.mean_stress_scheme()),
        pivot_start: format!("{:?}", s.pivot_start()),
        phases: timers
            .rows()
            .iter()
            .map(|(k, v)| (k.to_string(), *v))
            .collect(),
    })
}

fn run_dim<D: SceneDim>(spec: &Spec, work: f64) -> Result<BenchRun> {
    let b = build::<D>(&scene(spec)?)?;
    match spec.model {
        Model::Elastic => time(
            &b,
            LinearElastic::new(b.materials.clone())?,
            Never,
            spec,
            work,
        ),
        Model::Plastic | Model::PlasticInf | Model::PlasticZone => {
            time(&b, plastic_model(&b)?, Never, spec, work)
        }
        Model::Fracture => time(
            &b,
            LinearElastic::new(b.materials.clone())?,
            MaxNormalStress::new(FRACTURE_STRENGTH)?,
            spec,
            work,
        ),
    }
}

/// CPU time of this process (user plus system), s, from `/proc/self/stat`; `None`
/// where that file does not exist.
pub fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    // Linux reports in USER_HZ, 100 per second on every mainstream configuration.
    Some(ticks / 100.0)
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism()
        .map(|n| n.get())
        .unwrap_or(1);
    format!("{cpu}, {cores} hardware threads")
}

/// The runs of the quick or the full bench.
fn specs(quick: bool, threads: &[usize]) -> Vec<Spec> {
    let sizes3: &[usize] = if quick {
        &[1_000, 10_000, 100_000]
    } else {
        &[1_000, 10_000, 100_000, 1_000_000]
    };
    let mut v = Vec::new();
    for &model in &[Model::Elastic, Model::Plastic] {
        for &target in sizes3 {
            for &t in threads {
                v.push(Spec {
                    model,
                    dim: 3,
                    target,
                    threads: t,
                });
            }
        }
    }
    // What the elastic path would pay for the plastic code, what a plastic zone costs,
    // and what switching with the new-contact search costs.
    for model in [Model::PlasticInf, Model::PlasticZone, Model::Fracture] {
        v.push(Spec {
            model,
            dim: 3,
            target: 100_000,
            threads: 1,
        });
    }
    // 2D: the elastic block of the 3D comparison, and plastic blocks small enough to
    // yield within the run, as in 3D.
    let runs_2d = [
        (Model::Elastic, 100_000),
        (Model::Plastic, 1_000),
        (Model::Plastic, 10_000),
        (Model::Plastic, 100_000),
    ];
    for (model, target) in runs_2d {
        for &t in threads {
            v.push(Spec {
                model,
                dim: 2,
                target,
                threads: t,
            });
        }
    }
    v
}

/// The run of median wall time among repetitions of one run (the lower median of an
/// even count), with every repetition's wall time.
fn median_run(mut reps: Vec<BenchRun>) -> BenchRun {
    let walls: Vec<f64> = reps.iter().map(|r| r.wall_s).collect();
    let mut order: Vec<usize> = (0..reps.len()).collect();
    order.sort_by(|&a, &b| walls[a].total_cmp(&walls[b]));
    let mut r = reps.swap_remove(order[(order.len() - 1) / 2]);
    r.repeats = walls.len();
    r.wall_s_runs = walls;
    r
}

/// The table line and the notes of one run.
fn describe(r: &BenchRun) -> Vec<String> {
    let mut lines = vec![format!(
        "{:<12} {:<16} {:<5} {:>9} {:>3} {:>6} {:>8.3} {:>11.3e} {:>8.1} {:>7.0} {:>6.2}",
        r.model,
        r.dimension,
        r.lattice,
        r.automata,
        r.threads,
        r.steps,
        r.wall_s,
        r.automaton_steps_per_s,
        r.ns_per_automaton_step,
        r.bytes_per_automaton,
        r.sweeps_per_step
    )];
    if r.repeats > 1 {
        let min = r.wall_s_runs.iter().copied().fold(f64::INFINITY, f64::min);
        let max = r.wall_s_runs.iter().copied().fold(0.0, f64::max);
        lines.push(format!(
            "    median of {} runs; wall {:.3}-{:.3} s",
            r.repeats, min, max
        ));
    }
    if let Some(c) = r.cpu_s.filter(|&c| c > 0.0) {
        lines.push(format!(
            "    cpu {:.3} s: {:.3e} automaton-steps per CPU-second",
            c,
            r.automata as f64 * r.steps as f64 / c
        ));
    }
    if r.plastic_steps > 0 {
        lines.push(format!(
            "    {} yielding steps, {:.2} plastic corrector passes per yielding step",
            r.plastic_steps, r.plastic_passes_per_step
        ));
    }
    let total: f64 = r.phases.iter().map(|p| p.1).sum::<f64>().max(1e-12);
    let phases: Vec<String> = r
        .phases
        .iter()
        .filter(|p| p.1 > 0.0)
        .map(|(k, v)| format!("{k} {:.0}%", 100.0 * v / total))
        .collect();
    lines.push(format!("    {}", phases.join(", ")));
    lines
}

/// Runs the bench, each run `repeat` times (the runs of a round in turn), and prints a
/// table of the runs of median wall time; writes JSON to `json` when given.
pub fn main(
    quick: bool,
    json: Option<&Path>,
    threads: Option<usize>,
    filter: Option<&str>,
    repeat: usize,
) -> Result<()> {
    let threads: Vec<usize> = match threads {
        Some(t) => vec![t.max(1)],
        None => {
            let max = std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1);
            if max >= 2 {
                vec![1, 2]
            } else {
                vec![1]
            }
        }
    };
    let work = if quick { 2e6 } else { 1e7 };
    let machine = machine();
    // With the JSON on standard output, the table goes to standard error.
    let json_stdout = json.is_some_and(|p| p.as_os_str() == "-");
    let say = |line: String| {
        if json_stdout {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
    };
    say(format!("mca bench on {machine}"));
    let header = format!(
        "{:<12} {:<16} {:<5} {:>9} {:>3} {:>6} {:>8} {:>11} {:>8} {:>7} {:>6}",
        "model",
        "dimension",
        "lat",
        "automata",
        "thr",
        "steps",
        "wall s",
        "aut-steps/s",
        "ns/a-s",
        "B/aut",
        "sweeps"
    );
    let repeat = repeat.max(1);
    if repeat == 1 {
        say(header.clone());
    }
    let chosen: Vec<(String, Spec)> = specs(quick, &threads)
        .into_iter()
        .map(|spec| {
            let label = format!(
                "{}/{}/{}",
                spec.model.name(),
                if spec.dim == 3 { "3d" } else { "2d" },
                spec.target
            );
            (label, spec)
        })
        .filter(|(label, _)| filter.is_none_or(|f| label.contains(f)))
        .collect();
    let mut reps: Vec<Vec<BenchRun>> = vec![Vec::new(); chosen.len()];
    for round in 0..repeat {
        for ((label, spec), done) in chosen.iter().zip(&mut reps) {
            let r = match spec.dim {
                2 => run_dim::<D2>(spec, work)?,
                _ => run_dim::<D3>(spec, work)?,
            };
            if repeat == 1 {
                describe(&r).into_iter().for_each(&say);
            } else {
                say(format!(
                    "round {}/{repeat}: {label} on {} thread(s): {:.1} ns/a-s",
                    round + 1,
                    spec.threads,
                    r.ns_per_automaton_step
                ));
            }
            done.push(r);
        }
    }
    let runs: Vec<BenchRun> = reps.into_iter().map(median_run).collect();
    if repeat > 1 {
        say(header);
        runs.iter().flat_map(describe).for_each(&say);
    }
    let report = BenchReport { machine, runs };
    match json {
        Some(_) if json_stdout => println!("{}", serde_json::to_string_pretty(&report)?),
        Some(path) => {
            crate::atomic::write(path, serde_json::to_string_pretty(&report)?.as_bytes())?;
            say(format!("wrote {}", path.display()));
        }
        None => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run_of(wall_s: f64, steps: u64) -> BenchRun {
        BenchRun {
            model: "elastic".into(),
            dimension: "3d".into(),
            lattice: "fcc".into(),
            automata: 10,
            pairs: 60,
            threads: 1,
            steps,
            wall_s,
            repeats: 1,
            wall_s_runs: vec![wall_s],
            automaton_steps_per_s: 10.0 * steps as f64 / wall_s,
            bytes_per_automaton: 1000.0,
            memory: Vec::new(),
            ns_per_automaton_step: 1e8 * wall_s / steps as f64,
            cpu_s: None,
            sweeps_per_step: 1.0,
            plastic_steps: 0,
            plastic_passes_per_step: 0.0,
            mean_stress: String::new(),
            pivot_start: String::new(),
            phases: Vec::new(),
        }
    }

    /// The reported repetition is the one of median wall time (the lower one of an even
    /// count), with all of its fields, and every wall time in the order run.
    #[test]
    fn repetitions_report_the_median_run() {
        let r = median_run(vec![run_of(3.0, 1), run_of(1.0, 2), run_of(2.0, 3)]);
        assert_eq!((r.wall_s, r.steps, r.repeats), (2.0, 3, 3));
        assert_eq!(r.wall_s_runs, vec![3.0, 1.0, 2.0]);
        let r = median_run(vec![
            run_of(4.0, 1),
            run_of(1.0, 2),
            run_of(2.0, 3),
            run_of(3.0, 4),
        ]);
        assert_eq!((r.wall_s, r.steps), (2.0, 3));
        let r = median_run(vec![run_of(5.0, 7)]);
        assert_eq!((r.wall_s, r.repeats, r.wall_s_runs.len()), (5.0, 1, 1));
    }
}
