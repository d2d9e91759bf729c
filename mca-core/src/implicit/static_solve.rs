//! The linear static solve with prescribed displacements and loads.

use super::model::{ang_basis, AutomatonStresses, LinearModel, PairForces, Tangent};
use super::sparse::{FactorKind, Factorization};
use crate::error::{Error, Result};
use crate::math::{Dim, Real, VectorSpace};
use std::time::Instant;

/// Prescribed displacement and rotation components of a group of automata; the other
/// components stay free. Later constraints override earlier ones component by
/// component (as the explicit solver's velocity conditions do).
#[derive(Clone, Debug)]
pub struct Constraint {
    /// Name (for outputs).
    pub name: String,
    /// Automata of the group.
    pub group: Vec<u32>,
    /// Per displacement component (`D::N`): the prescribed value (m) or `None`.
    pub displacement: Vec<Option<Real>>,
    /// Per rotation component (1 in 2D, 3 in 3D): the prescribed value (rad) or
    /// `None`; an empty vector leaves the rotation free.
    pub rotation: Vec<Option<Real>>,
}

impl Constraint {
    /// Prescribed displacement components, free rotation.
    pub fn displacement(name: &str, group: Vec<u32>, displacement: Vec<Option<Real>>) -> Self {
        Constraint {
            name: name.into(),
            group,
            displacement,
            rotation: Vec::new(),
        }
    }

    /// Holds the rotation of every automaton of the group at zero (the explicit
    /// solver's `fix_rotation`).
    pub fn fix_rotation(mut self, components: usize) -> Self {
        self.rotation = vec![Some(0.0); components];
        self
    }
}

/// A total force (N) on a group, shared equally by its automata (the explicit solver's
/// [`crate::solver::ForceBc`] at one instant).
#[derive(Clone, Debug)]
pub struct Load {
    /// Name (for outputs).
    pub name: String,
    /// Automata of the group.
    pub group: Vec<u32>,
    /// Per component (`D::N`): the total force, N, or `None` for none.
    pub force: Vec<Option<Real>>,
}

/// What a static solve cost and how accurate it is.
#[derive(Clone, Debug, Default)]
pub struct SolveReport {
    /// Unknowns of the reduced system (free motion components and pivots).
    pub unknowns: usize,
    /// Stored entries of the reduced matrix.
    pub nonzeros: usize,
    /// Factorization used (`LDLT` or `LU`).
    pub method: &'static str,
    /// Relative residual `|A x - b|_inf / |b|_inf` after refinement.
    pub residual: Real,
    /// Assembly time, s.
    pub assemble_seconds: Real,
    /// Factorization time, s.
    pub factor_seconds: Real,
    /// Solve time (with refinement and post-processing), s.
    pub solve_seconds: Real,
}

/// Result of a static solve.
#[derive(Clone, Debug)]
pub struct StaticSolution<D: Dim> {
    /// Displacement of each automaton, m.
    pub displacement: Vec<D::Vector>,
    /// Rotation of each automaton, rad.
    pub rotation: Vec<D::AngVector>,
    /// Pair forces.
    pub pairs: PairForces<D>,
    /// Average stresses and pivots.
    pub stresses: AutomatonStresses<D>,
    /// Reaction of each constraint's group: the force the supports apply to hold it
    /// (sum over the group of `K x - f`), N.
    pub reactions: Vec<D::Vector>,
    /// Cost and accuracy.
    pub report: SolveReport,
}

impl<D: Dim> StaticSolution<D> {
    /// Mean displacement of a group, m.
    pub fn group_displacement(&self, group: &[u32]) -> D::Vector {
        let mut u = D::Vector::zero();
        for &g in group {
            u += self.displacement[g as usize];
        }
        u * (1.0 / group.len().max(1) as Real)
    }

    /// Volume-weighted mean average stress of a group, Pa.
    pub fn group_stress(&self, model: &LinearModel<D>, group: &[u32]) -> D::Sym {
        let mut s = D::Sym::default();
        let mut v = 0.0;
        for &g in group {
            s += self.stresses.stress[g as usize] * model.volume[g as usize];
            v += model.volume[g as usize];
        }
        s * (1.0 / v)
    }
}

impl<D: Dim> LinearModel<D> {
    /// Solves the linear static problem: prescribed components of `constraints`, loads
    /// `loads`, every other component and every pivot free; assembles the tangent first.
    ///
    /// The constraints must remove the rigid-body modes (checked: an error names the
    /// free mode). A statically determinate set of extra supports, e.g. one point held
    /// in the lateral directions of a tension test, carries no force when the rest of
    /// the loading is self-equilibrated, and so does not change the answer.
    pub fn solve_static(
        &self,
        constraints: &[Constraint],
        loads: &[Load],
    ) -> Result<StaticSolution<D>> {
        let t0 = Instant::now();
        let tangent = self.assemble();
        let assemble_seconds = t0.elapsed().as_secs_f64();
        let mut sol = self.solve_static_with(&tangent, constraints, loads, FactorKind::Auto)?;
        sol.report.assemble_seconds = assemble_seconds;
        Ok(sol)
    }

    /// [`LinearModel::solve_static`] on an assembled tangent, with a chosen
    /// factorization.
    pub fn solve_static_with(
        &self,
        tangent: &Tangent,
        constraints: &[Constraint],
        loads: &[Load],
        kind: FactorKind,
    ) -> Result<StaticSolution<D>> {
        let nd = self.dofs_per_automaton();
        let nr = nd - D::N;
        let nm = self.n_motion();
        let ntot = tangent.matrix.n;
        let n = self.len();
        // Prescribed values per motion component.
        let mut prescribed: Vec<Option<Real>> = vec![None; nm];
        for c in constraints {
            check_group(&c.name, &c.group, n)?;
            if c.displacement.len() != D::N || !(c.rotation.is_empty() || c.rotation.len() == nr) {
                return Err(Error::Invalid {
                    what: format!("constraint `{}`", c.name),
                    why: format!(
                        "{} displacement and {} rotation components given, {} and {} (or 0) expected",
                        c.displacement.len(),
                        c.rotation.len(),
                        D::N,
                        nr
                    ),
                });
            }
            for &a in &c.group {
                let base = a as usize * nd;
                for (k, v) in c.displacement.iter().enumerate() {
                    if let Some(v) = v {
                        prescribed[base + k] = Some(*v);
                    }
                }
                for (k, v) in c.rotation.iter().enumerate() {
                    if let Some(v) = v {
                        prescribed[base + D::N + k] = Some(*v);
                    }
                }
            }
        }
        self.check_rigid_modes(&prescribed)?;
        let mut f = vec![0.0; ntot];
        for l in loads {
            check_group(&l.name, &l.group, n)?;
            if l.force.len() != D::N {
                return Err(Error::Invalid {
                    what: format!("load `{}`", l.name),
                    why: format!(
                        "{} force components given, {} expected",
                        l.force.len(),
                        D::N
                    ),
                });
            }
            let share = 1.0 / l.group.len() as Real;
            for &a in &l.group {
                for (k, v) in l.force.iter().enumerate() {
                    if let Some(v) = v {
                        f[a as usize * nd + k] += v * share;
                    }
                }
            }
        }
        let mut free = Vec::with_capacity(ntot);
        let mut fixed = Vec::new();
        let mut fixed_val = Vec::new();
        for (i, p) in prescribed.iter().enumerate() {
            match p {
                Some(v) => {
                    fixed.push(i);
                    fixed_val.push(*v);
                }
                None => free.push(i),
            }
        }
        free.extend(nm..ntot);
        let mut pos = vec![usize::MAX; ntot];
        for (q, &i) in free.iter().enumerate() {
            pos[i] = q;
        }
        let mut rhs: Vec<Real> = free.iter().map(|&i| f[i]).collect();
        let mut coupling = vec![0.0; free.len()];
        tangent
            .matrix
            .mul_sub_add(&pos, &fixed, &fixed_val, &mut coupling);
        for (r, c) in rhs.iter_mut().zip(&coupling) {
            *r -= c;
        }
        let a_ff = tangent.matrix.principal(&free);
        let t1 = Instant::now();
        let fact = Factorization::new(&a_ff, kind)?;
        let factor_seconds = t1.elapsed().as_secs_f64();
        let t2 = Instant::now();
        let (y, residual) = fact.solve_refined(&a_ff, &rhs, 3);
        if !(residual.is_finite() && residual < 1e-8) {
            return Err(Error::Invalid {
                what: "static solve".into(),
                why: format!(
                    "the {} factorization left a relative residual {residual:.3e}: the system \
                     is singular or ill-conditioned (a part of the specimen without supports, \
                     or an automaton without pairs?)",
                    fact.method()
                ),
            });
        }
        let mut x = vec![0.0; ntot];
        for (&i, &v) in fixed.iter().zip(&fixed_val) {
            x[i] = v;
        }
        for (&i, &v) in free.iter().zip(&y) {
            x[i] = v;
        }
        // Reactions: K x - f on the motion rows.
        let mut kx = vec![0.0; ntot];
        tangent.matrix.mul_vec(&x, &mut kx);
        let reactions = constraints
            .iter()
            .map(|c| {
                let mut r = D::Vector::zero();
                for &a in &c.group {
                    for k in 0..D::N {
                        let i = a as usize * nd + k;
                        let cur = r.get(k);
                        r.set(k, cur + kx[i] - f[i]);
                    }
                }
                r
            })
            .collect();
        let mut pivot = vec![0.0; n];
        for a in 0..n {
            let s = tangent.pivot_slot[a];
            if s != u32::MAX {
                pivot[a] = x[nm + s as usize];
            }
        }
        let motion = &x[..nm];
        self.fill_free_pivots(tangent, motion, &mut pivot);
        let pairs = self.pair_forces(motion, &pivot);
        let stresses = self.stresses(&pairs, &pivot);
        let mut displacement = Vec::with_capacity(n);
        let mut rotation = Vec::with_capacity(n);
        for a in 0..n {
            let (u, w) = self.motion_of(motion, a);
            displacement.push(u);
            rotation.push(w);
        }
        let solve_seconds = t2.elapsed().as_secs_f64();
        Ok(StaticSolution {
            displacement,
            rotation,
            pairs,
            stresses,
            reactions,
            report: SolveReport {
                unknowns: free.len(),
                nonzeros: a_ff.nnz(),
                method: fact.method(),
                residual,
                assemble_seconds: 0.0,
                factor_seconds,
                solve_seconds,
            },
        })
    }

    /// Refuses constraints that leave a rigid-body mode (translation or rotation of the
    /// whole specimen) free.
    fn check_rigid_modes(&self, prescribed: &[Option<Real>]) -> Result<()> {
        let nd = self.dofs_per_automaton();
        let nr = nd - D::N;
        let nmodes = D::N + nr;
        let n = self.len();
        let mut centre = D::Vector::zero();
        for p in &self.positions {
            centre += *p;
        }
        centre = centre * (1.0 / n as Real);
        let size = self
            .positions
            .iter()
            .map(|p| (*p - centre).norm())
            .fold(0.0, Real::max)
            .max(Real::MIN_POSITIVE);
        // Gram matrix of the rigid modes restricted to the prescribed components.
        let mut gram = vec![0.0; nmodes * nmodes];
        let mut row = vec![0.0; nmodes];
        for a in 0..n {
            let rel = (self.positions[a] - centre) * (1.0 / size);
            for k in 0..nd {
                if prescribed[a * nd + k].is_none() {
                    continue;
                }
                for (m, v) in row.iter_mut().enumerate() {
                    *v = if m < D::N {
                        (k == m) as u8 as Real
                    } else {
                        let w = ang_basis::<D>(m - D::N);
                        if k < D::N {
                            D::ang_cross(&w, &rel).get(k)
                        } else {
                            w.get(k - D::N)
                        }
                    };
                }
                for r in 0..nmodes {
                    for c in 0..nmodes {
                        gram[r * nmodes + c] += row[r] * row[c];
                    }
                }
            }
        }
        let g = nalgebra::DMatrix::from_row_slice(nmodes, nmodes, &gram);
        let eig = g.clone().symmetric_eigen();
        let gmax = eig.eigenvalues.iter().cloned().fold(0.0, Real::max);
        for (m, &ev) in eig.eigenvalues.iter().enumerate() {
            if ev <= 1e-10 * gmax {
                let v = eig.eigenvectors.column(m);
                let mut parts = Vec::new();
                let names = ["x", "y", "z"];
                for (q, c) in v.iter().enumerate() {
                    if c.abs() > 0.1 {
                        let what = if q < D::N {
                            format!("translation {}", names[q])
                        } else if nr == 1 {
                            "rotation about z".to_string()
                        } else {
                            format!("rotation about {}", names[q - D::N])
                        };
                        parts.push(format!("{c:+.2} {what}"));
                    }
                }
                return Err(Error::Invalid {
                    what: "constraints".into(),
                    why: format!(
                        "the prescribed components leave a rigid-body mode free ({}); \
                         hold a point or a line of the specimen in the free directions",
                        parts.join(", ")
                    ),
                });
            }
        }
        Ok(())
    }
}

fn check_group(name: &str, group: &[u32], n: usize) -> Result<()> {
    if group.is_empty() {
        return Err(Error::Invalid {
            what: format!("group `{name}`"),
            why: "the group selects no automaton".into(),
        });
    }
    if let Some(a) = group.iter().find(|&&a| a as usize >= n) {
        return Err(Error::Invalid {
            what: format!("group `{name}`"),
            why: format!("automaton {a} does not exist"),
        });
    }
    Ok(())
}
