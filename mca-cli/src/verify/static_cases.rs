//! Static-solver verification cases: the uniaxial tension scenes of [`super::elastic`]
//! (3D FCC, 2D hexagonal in plane strain and plane stress) solved by `solver = "static"`
//! and by the damped explicit solver.
//!
//! Two kinds of rows per case: the static solution against the analytic constants
//! (the tolerances of the elastic cases: 1 % on E, 2 % on nu, for the gauge section;
//! report-only for the specimen-level apparent values), and the static solution against
//! the explicit one of the same scene (`*_vs_explicit`: expected = explicit value,
//! tolerance 0.1 %), both for the gauge-section and the apparent (specimen-level) E and
//! nu. The explicit rows are listed too, with `"solver": "explicit"`.

use super::elastic::{Case as ElasticCase, Load};
use super::{CaseResult, Figure};
use anyhow::Result;

/// Agreement required between the static and the damped explicit solution.
const AGREEMENT: f64 = 1e-3;

/// One static-vs-explicit case.
#[derive(Clone, Debug)]
pub struct Case {
    /// Name (the elastic case's).
    pub name: String,
    /// `[run] linear_solver` of the static scene: `"direct"` or `"iterative"`.
    pub linear_solver: &'static str,
    elastic: ElasticCase,
}

/// The cases: the elastic uniaxial tension scenes of FCC and hex at the same sizes (the
/// aluminium ones, not the Poisson sweep), each with the direct and the iterative linear solver.
pub fn cases(quick: bool) -> Vec<Case> {
    super::elastic::cases(quick)
        .into_iter()
        .filter(|c| {
            c.load == Load::Uniaxial(1.0)
                && (c.lattice == "fcc" || c.lattice == "hex")
                && c.nu == super::elastic::NU
                && !c.surface
        })
        .flat_map(|c| {
            ["direct", "iterative"].map(|linear_solver| Case {
                name: c.name.clone(),
                linear_solver,
                elastic: c.clone(),
            })
        })
        .collect()
}

impl Case {
    /// The case's own name: `<elastic case>-static` (direct) or
    /// `<elastic case>-static-iterative`.
    pub fn static_name(&self) -> String {
        match self.linear_solver {
            "direct" => format!("{}-static", self.name),
            s => format!("{}-static-{s}", self.name),
        }
    }

    /// The scene run by the static solver: the elastic case's with `solver = "static"`
    /// and the case's `linear_solver`.
    pub fn static_scene(&self) -> String {
        self.elastic.scene().replacen(
            "[run]\n",
            &format!(
                "[run]\nsolver = \"static\"\nlinear_solver = \"{}\"\n",
                self.linear_solver
            ),
            1,
        )
    }

    /// Runs the static solver and compares with the explicit results of the same
    /// elastic case (`explicit`, when the suite already ran it; otherwise it is run).
    pub fn run(
        &self,
        explicit: Option<&[CaseResult]>,
        figures: &mut Vec<Figure>,
    ) -> Result<Vec<CaseResult>> {
        let name = self.static_name();
        let mut own = Vec::new();
        let mut stat = self.elastic.run_text(&self.static_scene(), &mut own)?;
        let mut expl = match explicit {
            Some(rows) => rows.to_vec(),
            None => self.elastic.run(&mut Vec::new())?,
        };
        // The static solution's curve, under the case's own name with a suffix.
        figures.extend(own.into_iter().map(|mut f| {
            f.case = name.clone();
            f.measured_label = format!("{} (static solver)", f.measured_label);
            f
        }));
        let mut out = Vec::new();
        for r in &stat {
            if r.solver != "static" {
                anyhow::bail!("case {name}: the static scene ran the {} solver", r.solver);
            }
            let Some(e) = expl.iter().find(|e| e.quantity == r.quantity) else {
                continue;
            };
            let mut c = CaseResult::new(
                &name,
                &r.dimension,
                &r.lattice,
                &format!("{}_vs_explicit", r.quantity),
                e.measured,
                r.measured,
                Some(AGREEMENT),
                r.automata,
                r.wall_s + e.wall_s,
            );
            c.solver = "static".into();
            out.push(c);
        }
        for r in stat.iter_mut().chain(expl.iter_mut()) {
            r.name.clone_from(&name);
        }
        out.extend(stat);
        out.extend(expl);
        Ok(out)
    }
}
