//! The end-of-run plots of a scene: the loading curve (a `strain` measure against a
//! stress measure) when the scene defines both, and the energy accounts against time.

use super::plot::{self, Axis, Curve, Plot, Unit};
use crate::build::{Built, Measure};
use crate::series::Series;
use anyhow::Result;
use mca_core::math::Dim;
use std::path::{Path, PathBuf};

/// Names of the strain and stress columns of the loading curve: the first `strain`
/// measure and, by preference, a `stress` measure along the same axis, any `stress`
/// measure, a `group-stress` of the matching normal component, any `group-stress`.
pub fn columns<D: Dim>(built: &Built<D>) -> Option<(String, String)> {
    let (strain, axis) = built.measures.iter().find_map(|m| match m {
        Measure::Strain { name, axis, .. } => Some((name.clone(), *axis)),
        _ => None,
    })?;
    let stress = |pred: &dyn Fn(&Measure) -> bool| {
        built.measures.iter().find(|m| pred(m)).map(|m| match m {
            Measure::Strain { name, .. }
            | Measure::Stress { name, .. }
            | Measure::GroupStress { name, .. } => name.clone(),
        })
    };
    let s = stress(&|m| matches!(m, Measure::Stress { axis: a, .. } if *a == axis))
        .or_else(|| stress(&|m| matches!(m, Measure::Stress { .. })))
        .or_else(|| {
            stress(&|m| matches!(m, Measure::GroupStress { component: c, .. } if *c == axis))
        })
        .or_else(|| stress(&|m| matches!(m, Measure::GroupStress { .. })))?;
    Some((strain, s))
}

fn points(series: &Series, x: &str, y: &str) -> Option<Vec<(f64, f64)>> {
    let (kx, ky) = (series.column(x)?, series.column(y)?);
    Some(series.rows.iter().map(|r| (r[kx], r[ky])).collect())
}

/// The loading-curve plot, when the scene has one.
pub fn loading_plot<D: Dim>(built: &Built<D>, series: &Series, title: &str) -> Option<Plot> {
    let (x, y) = columns(built)?;
    Some(Plot {
        title: format!("{title}: loading curve"),
        curves: vec![Curve {
            label: format!("{y} against {x}"),
            points: points(series, &x, &y)?,
            dashed: false,
        }],
        x: Axis {
            name: x,
            unit: Unit::Strain,
        },
        y: Axis {
            name: y,
            unit: Unit::Pascal,
        },
    })
}

/// The energy accounts against time.
pub fn energy_plot(series: &Series, title: &str) -> Option<Plot> {
    let curves: Vec<Curve> = [
        "kinetic_energy",
        "pair_work",
        "external_work",
        "damping_work",
    ]
    .iter()
    .filter_map(|c| {
        Some(Curve {
            label: c.replace('_', " "),
            points: points(series, "time", c)?,
            dashed: false,
        })
    })
    .collect();
    (!curves.is_empty()).then(|| Plot {
        title: format!("{title}: energies"),
        x: Axis {
            name: "time".into(),
            unit: Unit::Second,
        },
        y: Axis {
            name: "energy".into(),
            unit: Unit::Joule,
        },
        curves,
    })
}

/// Writes `loading_curve.{png,svg}` (when the scene has a loading curve) and
/// `energy.{png,svg}` into `dir`; returns the stems written.
pub fn write<D: Dim>(
    dir: &Path,
    built: &Built<D>,
    series: &Series,
    title: &str,
) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    if series.rows.len() < 2 {
        return Ok(out);
    }
    if let Some(p) = loading_plot(built, series, title) {
        let stem = dir.join("loading_curve");
        plot::write(&p, &stem)?;
        out.push(stem);
    }
    if let Some(p) = energy_plot(series, title) {
        let stem = dir.join("energy");
        plot::write(&p, &stem)?;
        out.push(stem);
    }
    Ok(out)
}
