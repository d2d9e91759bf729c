//! The plot of a verification case: the measured curve against the analytic one, like
//! the figures of the MCA papers.

use crate::output::plot::{self, Axis, Curve, Plot, Unit};
use anyhow::Result;
use std::path::{Path, PathBuf};

/// A measured curve and its analytic counterpart, strain (1) against stress (Pa).
#[derive(Clone, Debug)]
pub struct Figure {
    /// Case name (the file stem).
    pub case: String,
    /// Horizontal quantity, e.g. `gauge strain eps_yy`.
    pub x: String,
    /// Vertical quantity, e.g. `core stress sigma_yy`.
    pub y: String,
    /// What the measurement is, for the legend.
    pub measured_label: String,
    /// Measured points.
    pub measured: Vec<(f64, f64)>,
    /// What the reference is, for the legend.
    pub analytic_label: String,
    /// Analytic points.
    pub analytic: Vec<(f64, f64)>,
}

/// Writes `<dir>/<case>.{png,svg}` for each figure; returns the stems.
pub fn write_all(dir: &Path, figures: &[Figure]) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for f in figures {
        let p = Plot {
            title: f.case.clone(),
            x: Axis {
                name: f.x.clone(),
                unit: Unit::Strain,
            },
            y: Axis {
                name: f.y.clone(),
                unit: Unit::Pascal,
            },
            curves: vec![
                Curve {
                    label: f.measured_label.clone(),
                    points: f.measured.clone(),
                    dashed: false,
                },
                Curve {
                    label: f.analytic_label.clone(),
                    points: f.analytic.clone(),
                    dashed: true,
                },
            ],
        };
        let stem = dir.join(&f.case);
        plot::write(&p, &stem)?;
        out.push(stem);
    }
    Ok(out)
}
