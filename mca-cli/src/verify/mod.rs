//! `mca verify`: the verification suite against analytic solutions.
//!
//! Each case builds a scene from text (the same path a user's scene takes), runs it
//! quasi-statically, and compares measured quantities with the continuum values.
//! JSON: `{"cases":[{"name","dimension","lattice","quantity","expected","measured",
//! "rel_error","tolerance","passed","automata","wall_s","solver"}]}`.

mod bending;
mod brazilian;
mod contact;
mod critical_step;
pub mod elastic;
mod figure;
mod fracture;
mod hole;
mod plastic;
mod plastic_flow;
mod plastic_paths;
mod static_cases;
mod wave;

pub use figure::Figure;
pub mod stability;

use anyhow::Result;
use serde::Serialize;
use std::path::Path;

/// One measured quantity of one case.
#[derive(Clone, Debug, Serialize)]
pub struct CaseResult {
    /// Case name.
    pub name: String,
    /// `3d`, `2d-plane-strain` or `2d-plane-stress`.
    pub dimension: String,
    /// `sc`, `fcc`, `hcp`, `square` or `hex`.
    pub lattice: String,
    /// Quantity from the documented vocabulary (`youngs_modulus`, `poisson_ratio`, ...).
    pub quantity: String,
    /// Analytic value (SI units).
    pub expected: f64,
    /// Measured value.
    pub measured: f64,
    /// `|measured - expected| / |expected|` (for an expected 0: `|measured|` over the
    /// scale named in the case).
    pub rel_error: f64,
    /// Largest accepted `rel_error`; `null` for report-only cases.
    pub tolerance: Option<f64>,
    /// `rel_error <= tolerance` (true for report-only cases).
    pub passed: bool,
    /// Automata in the specimen.
    pub automata: usize,
    /// Wall time of the case, s.
    pub wall_s: f64,
    /// `explicit` or `static`.
    pub solver: String,
}

impl CaseResult {
    /// A result comparing `measured` with `expected`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        name: &str,
        dimension: &str,
        lattice: &str,
        quantity: &str,
        expected: f64,
        measured: f64,
        tolerance: Option<f64>,
        automata: usize,
        wall_s: f64,
    ) -> Self {
        let rel_error = ((measured - expected) / expected).abs();
        let passed = match tolerance {
            Some(t) => rel_error <= t,
            None => true,
        };
        CaseResult {
            name: name.into(),
            dimension: dimension.into(),
            lattice: lattice.into(),
            quantity: quantity.into(),
            expected,
            measured,
            rel_error,
            tolerance,
            passed,
            automata,
            wall_s,
            solver: "explicit".into(),
        }
    }
}

/// The case-name suffix of a 2D stress mode: `-pe`, `-ps`, or none in 3D (`None`).
fn mode_suffix(mode: Option<&str>) -> &'static str {
    match mode {
        Some("plane-strain") => "-pe",
        Some(_) => "-ps",
        None => "",
    }
}

/// The `dimension` of a case's results: `3d` without a 2D stress mode, else
/// `2d-plane-strain` or `2d-plane-stress`.
fn dimension_name(mode: Option<&str>) -> String {
    match mode {
        None => "3d".into(),
        Some(m) => format!("2d-{m}"),
    }
}

/// The last row's value of the series column `column` of case `case`'s run.
fn last_value(report: &crate::runner::RunReport, case: &str, column: &str) -> Result<f64> {
    let k = report
        .series
        .column(column)
        .ok_or_else(|| anyhow::anyhow!("case {case}: no column {column}"))?;
    report
        .series
        .rows
        .last()
        .map(|r| r[k])
        .ok_or_else(|| anyhow::anyhow!("case {case}: no rows"))
}

/// The aluminium of the static elastic cases (`bending`, `hole`): Young's modulus, Pa.
const ALU_YOUNG: f64 = 70e9;
/// Its Poisson's ratio.
const ALU_POISSON: f64 = 0.3;
/// Its density, kg/m^3.
const ALU_DENSITY: f64 = 2700.0;
/// The lattice spacing of those cases, m.
const SPACING: f64 = 1e-3;

/// The scene of a case from its text; a parse error names the case.
fn case_scene(name: &str, text: &str) -> Result<crate::scene::Scene> {
    toml::from_str(text).map_err(|e| anyhow::anyhow!("case {name}: {e}"))
}

/// Writes the scene file of every case into `dir` (to rerun one with `mca run`).
pub fn dump_scenes(quick: bool, filter: Option<&str>, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    let keep = |name: &str| filter.is_none_or(|f| name.contains(f));
    let mut scenes: Vec<(String, String)> = Vec::new();
    scenes.extend(
        elastic::cases(quick)
            .iter()
            .map(|c| (c.name.clone(), c.scene())),
    );
    scenes.extend(
        plastic::cases(quick)
            .iter()
            .map(|c| (c.name.to_string(), c.scene())),
    );
    for (name, text) in scenes.into_iter().filter(|(n, _)| keep(n)) {
        crate::atomic::write(&dir.join(format!("{name}.toml")), text.as_bytes())?;
    }
    for c in static_cases::cases(quick) {
        let name = c.static_name();
        if keep(&name) {
            crate::atomic::write(
                &dir.join(format!("{name}.toml")),
                c.static_scene().as_bytes(),
            )?;
        }
    }
    for c in fracture::cases(quick).iter().filter(|c| keep(c.name)) {
        crate::atomic::write(&dir.join(format!("{}.toml", c.name)), c.scene().as_bytes())?;
    }
    for c in contact::cases(quick).iter().filter(|c| keep(c.name)) {
        crate::atomic::write(&dir.join(format!("{}.toml", c.name)), c.scene().as_bytes())?;
    }
    for c in brazilian::cases().iter().filter(|c| keep(c.name)) {
        crate::atomic::write(&dir.join(format!("{}.toml", c.name)), c.scene().as_bytes())?;
    }
    for c in wave::cases(quick).iter().filter(|c| keep(&c.name)) {
        crate::atomic::write(&dir.join(format!("{}.toml", c.name)), c.scene().as_bytes())?;
    }
    for c in bending::cases(quick).iter().filter(|c| keep(&c.name)) {
        crate::atomic::write(&dir.join(format!("{}.toml", c.name)), c.scene().as_bytes())?;
    }
    for c in hole::cases().iter().filter(|c| keep(&c.name)) {
        crate::atomic::write(&dir.join(format!("{}.toml", c.name)), c.scene().as_bytes())?;
    }
    Ok(())
}

/// All cases, quick or full size.
pub fn cases(
    quick: bool,
    filter: Option<&str>,
    figures: &mut Vec<Figure>,
) -> Result<Vec<CaseResult>> {
    let mut out = Vec::new();
    // Explicit results of the elastic cases, by case name, for the static comparison.
    let mut explicit: Vec<(String, Vec<CaseResult>)> = Vec::new();
    for case in elastic::cases(quick) {
        if filter.is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        let rows = case.run(figures)?;
        out.extend(rows.iter().cloned());
        explicit.push((case.name, rows));
    }
    for case in plastic::cases(quick) {
        if filter.is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        out.extend(case.run(figures)?);
    }
    for case in static_cases::cases(quick) {
        let name = case.static_name();
        if filter.is_some_and(|f| !name.contains(f)) {
            continue;
        }
        let rows = explicit
            .iter()
            .find(|(n, _)| *n == case.name)
            .map(|(_, r)| r.as_slice());
        out.extend(case.run(rows, figures)?);
    }
    for case in fracture::cases(quick) {
        if filter.is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        out.extend(case.run()?);
    }
    for case in contact::cases(quick) {
        if filter.is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        out.extend(case.run()?);
    }
    for case in brazilian::cases() {
        if filter.is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        out.extend(case.run()?);
    }
    for case in critical_step::cases(quick) {
        if filter.is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        out.extend(case.run()?);
    }
    for case in wave::cases(quick) {
        if filter.is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        out.extend(case.run()?);
    }
    for case in bending::cases(quick) {
        if filter.is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        out.extend(case.run()?);
    }
    for case in hole::cases() {
        if filter.is_some_and(|f| !case.name.contains(f)) {
            continue;
        }
        out.extend(case.run()?);
    }
    Ok(out)
}

/// Prints the table, writes the JSON, and fails when a case fails.
pub fn main(
    quick: bool,
    json: Option<&Path>,
    filter: Option<&str>,
    plots: Option<&Path>,
) -> Result<()> {
    let mut figures = Vec::new();
    let results = cases(quick, filter, &mut figures)?;
    if let Some(dir) = plots {
        let written = figure::write_all(dir, &figures)?;
        println!("wrote {} plots into {}", written.len(), dir.display());
    }
    println!(
        "{:<34} {:<16} {:<6} {:<16} {:>13} {:>13} {:>9} {:>7} {:>6} {:>8} {:<8}",
        "case",
        "dimension",
        "lat",
        "quantity",
        "expected",
        "measured",
        "rel_err",
        "tol",
        "ok",
        "automata",
        "solver"
    );
    for r in &results {
        println!(
            "{:<34} {:<16} {:<6} {:<16} {:>13.5e} {:>13.5e} {:>9.2e} {:>7} {:>6} {:>8} {:<8}",
            r.name,
            r.dimension,
            r.lattice,
            r.quantity,
            r.expected,
            r.measured,
            r.rel_error,
            r.tolerance.map_or("-".to_string(), |t| format!("{t:.0e}")),
            if r.passed { "yes" } else { "NO" },
            r.automata,
            r.solver
        );
    }
    if let Some(path) = json {
        let doc = serde_json::json!({ "cases": results });
        crate::atomic::write(path, serde_json::to_string_pretty(&doc)?.as_bytes())?;
    }
    let failed: Vec<_> = results
        .iter()
        .filter(|r| !r.passed)
        .map(|r| format!("{} {}", r.name, r.quantity))
        .collect();
    println!(
        "{} passed, {} failed",
        results.len() - failed.len(),
        failed.len()
    );
    if !failed.is_empty() {
        anyhow::bail!("verification failed: {}", failed.join(", "));
    }
    Ok(())
}
