//! `mca bench --work-precision`: error against cost of the uniaxial elastic test.
//!
//! Runs `mca verify`'s 3D FCC tension case (the same scene builder and measurement) at
//! several block widths `w` (the block is `w x 2w x w` automaton sizes) and two
//! time-step factors (`[run] safety` 0.3, the default, and 0.5, the largest allowed),
//! and records for each run the wall and CPU time and the relative errors of E and nu,
//! gauge-section and apparent (specimen-level). Writes `work_precision.csv`,
//! `work_precision.{png,svg}` (gauge-section error against wall time, log-log, one
//! panel for E and one for nu) and `work_precision_apparent.{png,svg}` (the same with
//! the apparent errors). Each width also runs once more with the surface correction
//! (`[specimen] surface_correction`, code `mca-surface`, at the larger time-step factor
//! only: the errors do not depend on the step), which removes most of the apparent
//! errors' compliant surface layer. A peer CSV (`bench/peers/lammps_work_precision.py`,
//! same columns) is drawn on the same panels and compared with each of our variants:
//! nu error at equal cost, and cost at the peer's E error.

pub mod compare;
pub mod table;

use crate::output::loglog::{LogLog, Panel, Series};
use crate::output::plot;
use crate::verify::elastic::Case;
use anyhow::{anyhow, Result};
use compare::Cost;
use std::path::Path;
use std::time::Instant;
use table::Point;

/// Block widths (automaton sizes) of the quick and the full study.
fn widths(quick: bool) -> &'static [usize] {
    if quick {
        &[4, 6, 8, 12]
    } else {
        &[4, 6, 8, 12, 16]
    }
}

/// `[run] safety` factors: the default and the largest allowed.
const SAFETY: [f64; 2] = [0.3, 0.5];

/// Code name of the runs with the surface correction.
const SURFACE_CODE: &str = "mca-surface";

/// Runs the tension case of width `w` at time-step factor `safety`, with the surface
/// correction when `surface`.
fn run_one(w: usize, safety: f64, surface: bool) -> Result<Point> {
    let mut case = Case::tension_fcc(&format!("work-precision-w{w}"), w);
    case.surface = surface;
    let text = case
        .scene()
        .replacen("[run]\n", &format!("[run]\nsafety = {safety}\n"), 1);
    let cpu0 = crate::bench::cpu_seconds();
    let start = Instant::now();
    let (rows, steps, dt) = case.run_text_steps(&text, &mut Vec::new())?;
    let wall = start.elapsed().as_secs_f64();
    let cpu = cpu0.zip(crate::bench::cpu_seconds()).map(|(a, b)| b - a);
    let row = |q: &str| {
        rows.iter()
            .find(|r| r.quantity == q)
            .ok_or_else(|| anyhow!("case {}: no {q} measured", case.name))
    };
    let (e, nu) = (row("youngs_modulus")?, row("poisson_ratio")?);
    let (ea, nua) = (
        row("apparent_youngs_modulus")?,
        row("apparent_poisson_ratio")?,
    );
    Ok(Point {
        code: if surface { SURFACE_CODE } else { "mca" }.into(),
        width: w,
        automata: e.automata,
        dt_factor: safety,
        steps,
        dt_s: dt,
        wall_s: wall,
        cpu_s: cpu,
        youngs_modulus: e.measured,
        poisson_ratio: nu.measured,
        apparent_youngs_modulus: ea.measured,
        apparent_poisson_ratio: nua.measured,
        e_error: e.rel_error,
        nu_error: nu.rel_error,
        apparent_e_error: ea.rel_error,
        apparent_nu_error: nua.rel_error,
    })
}

/// Series of one code, one per time-step factor, in order of width.
fn series(points: &[Point], colour: usize, err: fn(&Point) -> f64) -> Vec<Series> {
    let mut factors: Vec<f64> = points.iter().map(|p| p.dt_factor).collect();
    factors.sort_by(f64::total_cmp);
    factors.dedup();
    let code = points.first().map_or("", |p| p.code.as_str());
    let what = if code.starts_with("mca") {
        "safety"
    } else {
        "dt dx/c_P ="
    };
    factors
        .iter()
        .enumerate()
        .map(|(k, &f)| {
            let mut pts: Vec<&Point> = points.iter().filter(|p| p.dt_factor == f).collect();
            pts.sort_by_key(|p| p.width);
            Series {
                label: format!("{code}, {what} {f}"),
                points: pts.iter().map(|p| (p.wall_s, err(p))).collect(),
                colour,
                dashed: k > 0,
            }
        })
        .collect()
}

/// The points of each code, in order of first appearance.
fn by_code(points: &[Point]) -> Vec<(String, Vec<Point>)> {
    let mut out: Vec<(String, Vec<Point>)> = Vec::new();
    for p in points {
        match out.iter_mut().find(|(c, _)| *c == p.code) {
            Some((_, v)) => v.push(p.clone()),
            None => out.push((p.code.clone(), vec![p.clone()])),
        }
    }
    out
}

/// The figure: E and nu errors against wall time, gauge-section (`gauge`) or apparent.
fn figure(ours: &[Point], peer: &[Point], gauge: bool) -> LogLog {
    let what = if gauge {
        "gauge section"
    } else {
        "apparent (specimen)"
    };
    let panel = |title: &str, err: fn(&Point) -> f64| {
        let mut s: Vec<Series> = by_code(ours)
            .iter()
            .enumerate()
            // Colour 1 is the peer's.
            .flat_map(|(k, (_, pts))| series(pts, if k == 0 { 0 } else { k + 1 }, err))
            .collect();
        if !peer.is_empty() {
            s.extend(series(peer, 1, err));
        }
        Panel {
            title: format!("{title}, {what}"),
            x: "wall time (s)".into(),
            y: "relative error".into(),
            series: s,
        }
    };
    let panels = if gauge {
        vec![
            panel("Young's modulus", |p| p.e_error),
            panel("Poisson's ratio", |p| p.nu_error),
        ]
    } else {
        vec![
            panel("Young's modulus", |p| p.apparent_e_error),
            panel("Poisson's ratio", |p| p.apparent_nu_error),
        ]
    };
    LogLog { panels }
}

fn print_row(p: &Point) {
    println!(
        "{:<16} {:>3} {:>7} {:>5} {:>6} {:>9.3e} {:>8.2} {:>8} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e}",
        p.code,
        p.width,
        p.automata,
        p.dt_factor,
        p.steps,
        p.dt_s,
        p.wall_s,
        p.cpu_s.map_or("-".to_string(), |c| format!("{c:.2}")),
        p.e_error,
        p.nu_error,
        p.apparent_e_error,
        p.apparent_nu_error
    );
}

fn fmt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or("-".into(), f)
}

/// Prints the two codes' errors and CPU times at equal width.
fn print_by_width(ours: &[Point], peer: &[Point]) {
    println!("\nat equal width (cheapest time step of each; CPU time)");
    println!(
        "{:>3} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}",
        "w", "cpu s", "peer", "E err", "peer", "nu err", "peer", "app E", "peer", "app nu", "peer"
    );
    let theirs = compare::cheapest_by_width(peer, Cost::Cpu);
    for o in compare::cheapest_by_width(ours, Cost::Cpu) {
        let Some(p) = theirs.iter().find(|p| p.width == o.width) else {
            continue;
        };
        let c = |p: &Point| p.cpu_s.unwrap_or(f64::NAN);
        println!(
            "{:>3} {:>8.2} {:>8.2} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e}",
            o.width,
            c(o),
            c(p),
            o.e_error,
            p.e_error,
            o.nu_error,
            p.nu_error,
            o.apparent_e_error,
            p.apparent_e_error,
            o.apparent_nu_error,
            p.apparent_nu_error
        );
    }
}

/// Prints both comparisons against the peer, for wall and CPU time, with the
/// gauge-section (`gauge`) or the apparent errors.
fn print_comparison(ours: &[Point], peer: &[Point], gauge: bool) {
    let what = if gauge { "gauge" } else { "apparent" };
    for cost in [Cost::Wall, Cost::Cpu] {
        let c = cost.name();
        println!("\nnu error ({what}) at equal {c} time (target: ours / peer <= 0.2)");
        println!(
            "{:>10} {:>11} {:>11} {:>9}",
            format!("{c} s"),
            "peer nu err",
            "ours",
            "ratio"
        );
        for r in compare::nu_at_cost(ours, peer, cost, gauge) {
            println!(
                "{:>10.2} {:>11.2e} {:>11} {:>9}",
                r.cost,
                r.peer,
                fmt(r.ours, |v| format!("{v:.2e}")),
                fmt(r.ratio(), |v| format!("{v:.3}"))
            );
        }
        println!("\n{c} time at the peer's E error ({what}) (target: peer / ours >= 20)");
        println!(
            "{:>11} {:>10} {:>10} {:>9}",
            "peer E err",
            format!("peer {c} s"),
            format!("ours {c} s"),
            "ratio"
        );
        for r in compare::cost_at_e(ours, peer, cost, gauge) {
            println!(
                "{:>11.2e} {:>10.2} {:>10} {:>9}",
                r.error,
                r.peer,
                fmt(r.ours, |v| format!("{v:.2}")),
                fmt(r.ratio(), |v| format!("{v:.1}"))
            );
        }
    }
}

/// Runs the study into `out` with `threads` worker threads (`replot`: reads the rows
/// of an earlier run from `out/work_precision.csv` instead); overlays and compares
/// `peer` (a CSV of the peer script) when given.
pub fn main(
    quick: bool,
    out: &Path,
    peer: Option<&Path>,
    threads: usize,
    replot: bool,
) -> Result<()> {
    // Read the peer file first: a bad path fails before minutes of runs.
    let peer_points = match peer {
        Some(p) => table::read_csv(p)?,
        None => Vec::new(),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    println!(
        "work-precision: uniaxial tension of FCC blocks w x 2w x w (mca verify's tension case), {threads} thread(s)"
    );
    println!(
        "{:<16} {:>3} {:>7} {:>5} {:>6} {:>9} {:>8} {:>8} {:>9} {:>9} {:>9} {:>9}",
        "code",
        "w",
        "automata",
        "dt_f",
        "steps",
        "dt s",
        "wall s",
        "cpu s",
        "E err",
        "nu err",
        "app E err",
        "app nu err"
    );
    let csv = out.join("work_precision.csv");
    let mut points = Vec::new();
    if replot {
        points = table::read_csv(&csv)?;
        points.iter().for_each(print_row);
    } else {
        for &w in widths(quick) {
            let runs = SAFETY.iter().map(|&f| (f, false));
            for (safety, surface) in runs.chain([(SAFETY[1], true)]) {
                let p = pool.install(|| run_one(w, safety, surface))?;
                print_row(&p);
                points.push(p);
            }
        }
    }
    for p in &peer_points {
        print_row(p);
    }
    std::fs::create_dir_all(out).map_err(|e| anyhow!("cannot create {}: {e}", out.display()))?;
    if !replot {
        crate::atomic::write(&csv, table::to_csv(&points).as_bytes())?;
    }
    let stem = out.join("work_precision");
    plot::write(&figure(&points, &peer_points, true), &stem)?;
    let apparent = out.join("work_precision_apparent");
    plot::write(&figure(&points, &peer_points, false), &apparent)?;
    println!(
        "wrote {}, {}.{{png,svg}} (gauge-section errors), {}.{{png,svg}} (apparent errors)",
        csv.display(),
        stem.display(),
        apparent.display()
    );
    if !peer_points.is_empty() {
        for (code, ours) in by_code(&points) {
            println!("\n== {code} against {} ==", peer_points[0].code);
            print_comparison(&ours, &peer_points, true);
            print_comparison(&ours, &peer_points, false);
            print_by_width(&ours, &peer_points);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::work_precision::table::tests::point;

    #[test]
    fn each_code_gets_its_own_colour_and_one_line_per_time_step_factor() {
        let mut ours = vec![
            point("mca", 1.0, 0.1, 0.1),
            point("mca", 2.0, 0.05, 0.05),
            point(SURFACE_CODE, 1.5, 0.01, 0.01),
        ];
        ours[1].dt_factor = 0.5;
        let peer = vec![point("lammps-peri-lps", 3.0, 0.2, 0.2)];
        let groups = by_code(&ours);
        assert_eq!(groups.len(), 2);
        assert_eq!((groups[0].0.as_str(), groups[0].1.len()), ("mca", 2));
        assert_eq!((groups[1].0.as_str(), groups[1].1.len()), (SURFACE_CODE, 1));
        let fig = figure(&ours, &peer, true);
        let colours: Vec<(usize, bool)> = fig.panels[0]
            .series
            .iter()
            .map(|s| (s.colour, s.dashed))
            .collect();
        // mca at two factors (solid, dashed), mca-surface, then the peer's colour 1.
        assert_eq!(colours, vec![(0, false), (0, true), (2, false), (1, false)]);
        assert!(fig.panels[0].series[2].label.starts_with(SURFACE_CODE));
    }
}
