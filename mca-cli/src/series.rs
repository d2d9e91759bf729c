//! The time series a run records: one row per output interval.

use crate::build::{Built, Measure};
use mca_core::math::{Dim, Real, VectorSpace};
use mca_core::response::ResponseFunction;
use mca_core::solver::Solver;
use mca_core::switching::SwitchingCriterion;

/// Column names and rows of numbers.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Column names (snake case, units in the docs).
    pub columns: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<Real>>,
}

impl Series {
    /// Column index by name.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }
}

/// Names of the series columns of a built scene.
pub fn columns<D: Dim>(built: &Built<D>) -> Vec<String> {
    let axes = ["x", "y", "z"];
    let mut c: Vec<String> = [
        "step",
        "time",
        "kinetic_energy",
        "pair_work",
        "external_work",
        "damping_work",
        "energy_balance",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for ax in axes.iter().take(D::N) {
        c.push(format!("momentum_{ax}"));
    }
    c.push("pivot_sweeps".into());
    c.push("max_von_mises".into());
    c.push("broken_pairs".into());
    c.push("fracture_work".into());
    c.push("friction_work".into());
    for m in &built.measures {
        c.push(match m {
            Measure::Strain { name, .. }
            | Measure::Stress { name, .. }
            | Measure::GroupStress { name, .. } => name.clone(),
        });
    }
    for b in &built.velocity_bcs {
        for ax in axes.iter().take(D::N) {
            c.push(format!("reaction_{}_{ax}", b.name));
        }
    }
    for b in &built.bodies {
        for ax in axes.iter().take(D::N) {
            c.push(format!("body_{}_f{ax}", b.name));
        }
        for ax in axes.iter().take(D::N) {
            c.push(format!("body_{}_u{ax}", b.name));
        }
        c.push(format!("body_{}_work", b.name));
        c.push(format!("body_{}_contacts", b.name));
    }
    c
}

/// One row of the series for the solver's current state.
pub fn row<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    built: &Built<D>,
    s: &Solver<D, R, S>,
    out: &mut Vec<Real>,
) {
    use mca_core::math::SymTensor;
    out.clear();
    out.push(s.step as Real);
    out.push(s.time);
    out.push(s.kinetic_energy());
    out.push(s.energy.pair_work);
    out.push(s.energy.external);
    out.push(s.energy.damping);
    out.push(s.energy_balance());
    let p = s.momentum();
    for k in 0..D::N {
        out.push(p.get(k));
    }
    out.push(s.last_sweeps as Real);
    let vm = s.stresses()[..s.automata.owned]
        .iter()
        .map(|t| t.von_mises())
        .fold(0.0, Real::max);
    out.push(vm);
    out.push(s.broken_pairs() as Real);
    out.push(s.energy.fracture);
    out.push(s.energy.friction);
    for m in &built.measures {
        out.push(match m {
            Measure::Strain {
                groups,
                axis,
                length,
                ..
            } => {
                let a = s
                    .group_centroid(&built.groups[groups[0]].members)
                    .get(*axis);
                let b = s
                    .group_centroid(&built.groups[groups[1]].members)
                    .get(*axis);
                ((b - a).abs() - length) / length
            }
            Measure::GroupStress {
                group, component, ..
            } => s.group_stress(&built.groups[*group].members).to_sym3().c[*component],
            Measure::Stress {
                boundary,
                axis,
                area,
                ..
            } => {
                // Sign: tension positive for the group on the max side of the axis.
                let r = s.reactions.get(*boundary).map_or(0.0, |r| r.get(*axis));
                let g = &built.velocity_bcs[*boundary].group;
                let c = s.group_centroid(g).get(*axis);
                let mid = {
                    let mut m = 0.0;
                    for a in 0..s.automata.owned {
                        m += s.automata.pos[a].get(*axis);
                    }
                    m / s.automata.owned as Real
                };
                if c >= mid {
                    r / area
                } else {
                    -r / area
                }
            }
        });
    }
    for r in &s.reactions {
        for k in 0..D::N {
            out.push(r.get(k));
        }
    }
    for b in &s.rigid.bodies {
        for k in 0..D::N {
            out.push(b.reaction.get(k));
        }
        for k in 0..D::N {
            out.push(b.displacement.get(k));
        }
        out.push(b.work);
        out.push(b.contacts as Real);
    }
}
