//! Critical time step from the stiffness (formulation 10.2): the largest eigenvalue of
//! `M^-1/2 K M^-1/2` of the linearised MCA system by Lanczos on the static solver's
//! matrix, for every lattice.
//!
//! Three rows per lattice: `critical_step_factor` = `dt_crit c_P / r0` with the
//! set-up of formulation 10.2 (no couples in 3D, its cell inertias) against the values
//! measured there on periodic lattices (plane strain in 2D; no reference for HCP,
//! report only); `critical_step_factor_scene`, the same for the scene's own model
//! (couples on, equal-volume sphere or disc inertia; report only); and
//! `critical_time_step` of the scene's model against the explicit solver's stable
//! estimate `0.5 r0 / c_P` (report only, but a failure if the estimate is not below
//! it: its `rel_error` is the margin the estimate leaves).

use super::CaseResult;
use crate::build::{build, SceneDim};
use crate::scene::Scene;
use anyhow::{bail, Result};
use mca_core::implicit::{LanczosOptions, LinearModel};
use mca_core::math::{D2, D3};

const E: f64 = 70e9;
const NU: f64 = 0.3;
const RHO: f64 = 2700.0;
const D: f64 = 1e-3;

/// One lattice.
#[derive(Clone, Debug)]
pub struct Case {
    /// Name.
    pub name: String,
    lattice: &'static str,
    dim: u8,
    /// Specimen extent in spacings.
    size: usize,
    /// `dt_crit c_P / r0` of formulation 10.2, if measured there.
    reference: Option<f64>,
    /// The cell's exact scalar inertia over `m r0^2` where the reference used it
    /// (cube and square 1/6, regular hexagon 5/36); `None`: the default sphere.
    cell_inertia: Option<f64>,
}

fn critical<Dm: mca_core::math::Dim>(
    model: &LinearModel<Dm>,
    name: &str,
) -> Result<mca_core::implicit::CriticalTimeStep> {
    // A Ritz residual of 1e-5 bounds the eigenvalue error by 1e-5 relative, 5e-6 on
    // the step: far below the tolerance of the comparison.
    let opts = LanczosOptions {
        tol: 1e-5,
        ..Default::default()
    };
    let ct = model.critical_time_step(&opts)?;
    if !ct.estimate.converged {
        bail!("case {name}: Lanczos did not converge ({:?})", ct.estimate);
    }
    Ok(ct)
}

/// The cases (the block sizes are the same quick or not: the estimate is cheap).
pub fn cases(_quick: bool) -> Vec<Case> {
    [
        ("sc", 3, Some(0.764), Some(1.0 / 6.0)),
        ("fcc", 3, Some(0.654), None),
        ("hcp", 3, None, None),
        ("square", 2, Some(0.764), Some(1.0 / 6.0)),
        ("hex", 2, Some(0.697), Some(5.0 / 36.0)),
    ]
    .into_iter()
    .map(|(lattice, dim, reference, cell_inertia)| Case {
        cell_inertia,
        name: format!("critical-step-{lattice}"),
        lattice,
        dim,
        size: if dim == 3 { 8 } else { 24 },
        reference,
    })
    .collect()
}

/// Tolerance on the factor: the references are periodic lattices, the specimens free
/// blocks whose surface automata are less stiff; 2 % covers that.
const TOL: f64 = 0.02;

impl Case {
    /// Scene text: a free block of aluminium.
    pub fn scene(&self) -> String {
        let dim = self.dim as usize;
        let hi = vec![format!("{:e}", self.size as f64 * D); dim].join(", ");
        let lo = vec!["0.0"; dim].join(", ");
        let mode = if dim == 2 {
            "mode = \"plane-strain\"\n"
        } else {
            ""
        };
        format!(
            "[scene]\nname = \"{}\"\ndimension = {dim}\n{mode}\n\
             [[material]]\nname = \"al\"\nyoung = {E:e}\npoisson = {NU}\ndensity = {RHO}\n\n\
             [lattice]\nkind = \"{}\"\nspacing = {D:e}\n\n\
             [specimen]\nshape = {{ type = \"box\", lo = [{lo}], hi = [{hi}] }}\n\n\
             [run]\nsteps = 1\n",
            self.name, self.lattice
        )
    }

    /// Runs the case.
    pub fn run(&self) -> Result<Vec<CaseResult>> {
        let scene = super::case_scene(&self.name, &self.scene())?;
        match self.dim {
            2 => self.measure::<D2>(&scene),
            _ => self.measure::<D3>(&scene),
        }
    }

    fn measure<Dm: SceneDim>(&self, scene: &Scene) -> Result<Vec<CaseResult>> {
        let start = std::time::Instant::now();
        let b = build::<Dm>(scene)?;
        let model = LinearModel::new(
            &b.packing,
            &b.materials,
            b.config.mode,
            b.config.couple_factors,
        )?;
        let ct = critical(&model, &self.name)?;
        // The set-up of the reference: no couples in 3D, the exact cell inertia where
        // formulation 10.2 used it.
        let mut reference_model = LinearModel::new(
            &b.packing,
            &b.materials,
            b.config.mode,
            if self.dim == 3 { [0.0; 2] } else { [1.0; 2] },
        )?;
        if let Some(jf) = self.cell_inertia {
            let r0 = b.packing.spacing;
            for (j, m) in reference_model
                .inertia
                .iter_mut()
                .zip(&reference_model.mass)
            {
                *j = jf * m * r0 * r0;
            }
        }
        let ct_ref = critical(&reference_model, &self.name)?;
        let wall = start.elapsed().as_secs_f64();
        let cp = b.materials[0].split(b.config.mode).p_wave;
        let r0 = b.packing.spacing;
        let factor = ct.dt_crit * cp / r0;
        let factor_ref = ct_ref.dt_crit * cp / r0;
        let dim = if self.dim == 3 {
            "3d".to_string()
        } else {
            "2d-plane-strain".to_string()
        };
        let n = b.packing.len();
        let row = |quantity: &str, expected: f64, measured: f64, tol: Option<f64>| {
            let mut c = CaseResult::new(
                &self.name,
                &dim,
                self.lattice,
                quantity,
                expected,
                measured,
                tol,
                n,
                wall,
            );
            c.solver = "static".into();
            c
        };
        let mut out = vec![
            match self.reference {
                Some(r) => row("critical_step_factor", r, factor_ref, Some(TOL)),
                // No reference: compare with the estimate's factor 0.5, report only.
                None => row("critical_step_factor", 0.5, factor_ref, None),
            },
            // The scene's own model (couples on, equal-volume sphere or disc inertia).
            row("critical_step_factor_scene", 0.5, factor, None),
        ];
        let mut margin = row("critical_time_step", b.stable_dt, ct.dt_crit, None);
        if ct.dt_crit <= b.stable_dt {
            // The explicit estimate would be unstable: that is a failure whatever the
            // reference says.
            margin.tolerance = Some(0.0);
            margin.passed = false;
        }
        out.push(margin);
        Ok(out)
    }
}
