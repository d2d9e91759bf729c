//! The linear static solve with prescribed displacements and loads.

use super::csr::Csr;
use super::iterative::{IterativeOptions, IterativeSolver, IterativeTimes};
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
    /// Linear solver used (`LDLT`, `LU`, `PCG+AMG` or `PCG+block-Jacobi`).
    pub method: &'static str,
    /// Relative residual `|A x - b|_inf / |b|_inf` after refinement (direct) or at the
    /// end of the iteration (iterative).
    pub residual: Real,
    /// Conjugate-gradient iterations (0 for a direct solve).
    pub iterations: usize,
    /// Inner pivot-solve iterations, summed (0 for a direct solve).
    pub inner_iterations: usize,
    /// Assembly time, s.
    pub assemble_seconds: Real,
    /// Factorization (or preconditioner set-up) time, s, including
    /// [`SolveReport::reduce_seconds`].
    pub factor_seconds: Real,
    /// Time to take the reduced system (free unknowns) out of the assembled matrix, s.
    pub reduce_seconds: Real,
    /// Solve time (with refinement and post-processing), s.
    pub solve_seconds: Real,
    /// Where the iterative solve's time went (all zero for a direct solve).
    pub iterative_times: IterativeTimes,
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
    /// Internal generalised force of the pair forces (forces, N; torques, N m; motion
    /// layout).
    pub internal: Vec<Real>,
    /// Average stresses and pivots.
    pub stresses: AutomatonStresses<D>,
    /// Reaction of each constraint's group: the force the supports apply to hold it
    /// (sum over the group of `K x - f`), N.
    pub reactions: Vec<D::Vector>,
    /// Largest reaction component of the automatic supports (N or N m); zero to
    /// round-off for self-equilibrated loads.
    pub support_reaction: Real,
    /// Stored elastic energy `x^T K x / 2`, J.
    pub energy: Real,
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

/// Which linear solver a [`StaticProblem`] uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LinearSolver {
    /// Sparse factorization.
    Direct(FactorKind),
    /// Preconditioned conjugate gradients on the condensed stiffness
    /// ([`super::iterative`]).
    Iterative(IterativeOptions),
    /// Iterative for large 3D systems (more than [`AUTO_ITERATIVE_3D`] automata) and
    /// very large 2D ones (more than [`AUTO_ITERATIVE_2D`]), direct otherwise.
    Auto(IterativeOptions),
}

impl Default for LinearSolver {
    fn default() -> Self {
        LinearSolver::Auto(IterativeOptions::default())
    }
}

impl From<FactorKind> for LinearSolver {
    fn from(k: FactorKind) -> Self {
        LinearSolver::Direct(k)
    }
}

/// `LinearSolver::Auto` takes the iterative solver for 3D specimens above this many
/// automata (measured crossover, docs/static-solver.md).
pub const AUTO_ITERATIVE_3D: usize = 2_000;
/// `LinearSolver::Auto` takes the iterative solver for 2D specimens above this many
/// automata (measured crossover, docs/static-solver.md).
pub const AUTO_ITERATIVE_2D: usize = 200_000;

impl LinearSolver {
    /// The concrete choice for `automata` automata in `dim` dimensions (resolves
    /// `Auto`).
    pub fn resolve(self, automata: usize, dim: usize) -> LinearSolver {
        match self {
            LinearSolver::Auto(o) => {
                let limit = if dim == 3 {
                    AUTO_ITERATIVE_3D
                } else {
                    AUTO_ITERATIVE_2D
                };
                if automata > limit {
                    LinearSolver::Iterative(o)
                } else {
                    LinearSolver::Direct(FactorKind::Auto)
                }
            }
            s => s,
        }
    }
}

enum Backend {
    /// The factorization and the reduced matrix it factors (for refinement).
    Direct(Factorization, super::sparse::SparseMatrix),
    Iterative(Box<IterativeSolver>),
}

/// A static problem with a fixed pattern of prescribed components, factored once: load
/// steps change the prescribed values and the loads, not the matrix.
pub struct StaticProblem<'m, D: Dim> {
    model: &'m LinearModel<D>,
    /// Pivot unknown of each automaton (see [`Tangent::pivot_slot`]).
    pivot_slot: Vec<u32>,
    /// Unknowns of the augmented system (motion and pivots).
    n_total: usize,
    /// Columns of the prescribed components at the free unknowns (row `k`: column
    /// `fixed[k]` of the tangent at the reduced positions), for the right-hand side.
    fixed_cols: Csr,
    /// Prescribed flag of every motion component.
    mask: Vec<bool>,
    /// Free unknowns (motion components, then every pivot), in reduced order.
    free: Vec<usize>,
    /// Prescribed motion components.
    fixed: Vec<usize>,
    backend: Backend,
    /// Components held at zero to remove the rigid-body modes the constraints left
    /// free (see [`StaticProblem::new`]).
    supports: Vec<usize>,
    assemble_seconds: Real,
    factor_seconds: Real,
    reduce_seconds: Real,
}

impl<'m, D: Dim> StaticProblem<'m, D> {
    /// Assembles and factors the problem whose prescribed components are those of
    /// `constraints` (their values are not used here).
    ///
    /// With `auto_support`, rigid-body modes the constraints leave free (e.g. the
    /// lateral translations and the rotation about the load axis of a tension test
    /// driven along one axis) are removed by holding, at the automaton nearest the
    /// centroid, as many components as there are free modes (chosen to be independent
    /// on those modes). These supports are statically determinate: under loads that do
    /// no work on the free modes (self-equilibrated), their reactions vanish and they do
    /// not change the solution; [`StaticSolution::support_reaction`] reports them.
    /// Without it, free modes are an error naming them.
    pub fn new(
        model: &'m LinearModel<D>,
        constraints: &[Constraint],
        solver: impl Into<LinearSolver>,
        auto_support: bool,
    ) -> Result<Self> {
        let solver = solver.into().resolve(model.len(), D::N);
        let t0 = Instant::now();
        let tangent = model.assemble();
        let assemble_seconds = t0.elapsed().as_secs_f64();
        let nm = model.n_motion();
        let ntot = tangent.matrix.n;
        let mut mask = vec![false; nm];
        for (i, v) in model.prescribed_values(constraints)?.iter().enumerate() {
            mask[i] = v.is_some();
        }
        let supports = if auto_support {
            model.supports_for_free_modes(&mask)
        } else {
            Vec::new()
        };
        for &i in &supports {
            mask[i] = true;
        }
        model.check_rigid_modes(&mask)?;
        let mut free = Vec::with_capacity(ntot);
        let mut fixed = Vec::new();
        for (i, &m) in mask.iter().enumerate() {
            if m {
                fixed.push(i);
            } else {
                free.push(i);
            }
        }
        free.extend(nm..ntot);
        let mut pos = vec![usize::MAX; ntot];
        for (q, &i) in free.iter().enumerate() {
            pos[i] = q;
        }
        let fixed_cols = Csr::select(
            &tangent.matrix,
            &fixed,
            &pos,
            None,
            0..fixed.len(),
            0..free.len(),
        );
        // The tangent is dropped as soon as the reduced system is taken out of it.
        let Tangent {
            matrix, pivot_slot, ..
        } = tangent;
        let t1 = Instant::now();
        let (backend, reduce_seconds) = match solver {
            LinearSolver::Iterative(opts) => {
                let it = model.iterative_solver(matrix, &free, opts)?;
                let t = it.blocks_seconds;
                (Backend::Iterative(Box::new(it)), t)
            }
            LinearSolver::Direct(_) | LinearSolver::Auto(_) => {
                let a_ff = matrix.principal(&free);
                drop(matrix);
                let t = t1.elapsed().as_secs_f64();
                let kind = match solver {
                    LinearSolver::Direct(k) => k,
                    _ => FactorKind::Auto,
                };
                // Nested dissection of the automata, each automaton's free components
                // and its pivot together.
                let mut order = Vec::with_capacity(free.len());
                let nd = model.dofs_per_automaton();
                for a in model.nested_dissection() {
                    for k in 0..nd {
                        let q = pos[a * nd + k];
                        if q != usize::MAX {
                            order.push(q);
                        }
                    }
                    let s = pivot_slot[a];
                    if s != u32::MAX {
                        order.push(pos[nm + s as usize]);
                    }
                }
                let fact = Factorization::with_order(&a_ff, kind, Some(&order))?;
                (Backend::Direct(fact, a_ff), t)
            }
        };
        let factor_seconds = t1.elapsed().as_secs_f64();
        Ok(StaticProblem {
            model,
            pivot_slot,
            n_total: ntot,
            fixed_cols,
            mask,
            free,
            fixed,
            backend,
            supports,
            assemble_seconds,
            factor_seconds,
            reduce_seconds,
        })
    }

    /// Unknowns of the augmented system (every motion component and every pivot, the
    /// prescribed ones included).
    pub fn total_unknowns(&self) -> usize {
        self.n_total
    }

    /// Motion components held by the automatic supports.
    pub fn supports(&self) -> &[usize] {
        &self.supports
    }

    /// Linear solver used (`LDLT`, `LU`, `PCG+AMG` or `PCG+block-Jacobi`).
    pub fn method(&self) -> &'static str {
        match &self.backend {
            Backend::Direct(f, _) => f.method(),
            Backend::Iterative(it) => it.method(),
        }
    }

    /// Unknowns and stored entries of the reduced system.
    pub fn size(&self) -> (usize, usize) {
        let nnz = match &self.backend {
            Backend::Direct(_, a_ff) => a_ff.nnz(),
            Backend::Iterative(it) => it.nonzeros(),
        };
        (self.free.len(), nnz)
    }

    /// Solves for prescribed values `constraints` (the same components as at
    /// [`StaticProblem::new`]) and loads `loads`.
    pub fn solve(&self, constraints: &[Constraint], loads: &[Load]) -> Result<StaticSolution<D>> {
        let model = self.model;
        let nd = model.dofs_per_automaton();
        let nm = model.n_motion();
        let ntot = self.n_total;
        let n = model.len();
        let prescribed = model.prescribed_values(constraints)?;
        for (i, p) in prescribed.iter().enumerate() {
            if p.is_some() != self.mask[i] && !(p.is_none() && self.supports.contains(&i)) {
                return Err(Error::Invalid {
                    what: "constraints".into(),
                    why: "the prescribed components differ from those the problem was \
                          factored for"
                        .into(),
                });
            }
        }
        let fixed_val: Vec<Real> = self
            .fixed
            .iter()
            .map(|&i| prescribed[i].unwrap_or(0.0))
            .collect();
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
        let t2 = Instant::now();
        let mut rhs: Vec<Real> = self.free.iter().map(|&i| f[i]).collect();
        let fc = &self.fixed_cols;
        for (k, &v) in fixed_val.iter().enumerate() {
            if v != 0.0 {
                for e in fc.ptr[k]..fc.ptr[k + 1] {
                    rhs[fc.idx[e] as usize] -= fc.val[e] * v;
                }
            }
        }
        let mut iterative_times = IterativeTimes::default();
        let (y, residual, iterations, inner_iterations) = match &self.backend {
            Backend::Direct(fact, a_ff) => {
                let (y, residual) = fact.solve_refined(a_ff, &rhs, 3);
                if !(residual.is_finite() && residual < 1e-8) {
                    return Err(Error::Invalid {
                        what: "static solve".into(),
                        why: format!(
                            "the {} factorization left a relative residual {residual:.3e}: \
                             the system is singular or ill-conditioned (a part of the \
                             specimen without supports, or an automaton without pairs?)",
                            fact.method()
                        ),
                    });
                }
                (y, residual, 0, 0)
            }
            Backend::Iterative(it) => {
                let (y, rep) = it.solve(&rhs)?;
                let mut ay = vec![0.0; y.len()];
                it.apply(&y, &mut ay);
                let norm =
                    |v: &mut dyn Iterator<Item = Real>| v.fold(0.0 as Real, |m, x| m.max(x.abs()));
                let bn = norm(&mut rhs.iter().copied());
                let rn = norm(&mut rhs.iter().zip(&ay).map(|(b, a)| b - a));
                let residual = if bn > 0.0 { rn / bn } else { 0.0 };
                iterative_times = rep.times;
                (y, residual, rep.iterations, rep.inner_iterations)
            }
        };
        let mut x = vec![0.0; ntot];
        for (&i, &v) in self.fixed.iter().zip(&fixed_val) {
            x[i] = v;
        }
        for (&i, &v) in self.free.iter().zip(&y) {
            x[i] = v;
        }
        let mut pivot = vec![0.0; n];
        for a in 0..n {
            let s = self.pivot_slot[a];
            if s != u32::MAX {
                pivot[a] = x[nm + s as usize];
            }
        }
        let motion = &x[..nm];
        model.fill_free_pivots(&self.pivot_slot, motion, &mut pivot);
        let pairs = model.pair_forces(motion, &pivot);
        let stresses = model.stresses(&pairs, &pivot);
        let internal = model.internal_forces(&pairs);
        // Reactions: K x - f on the motion rows, K x being minus the internal force.
        let kx = |i: usize| -internal[i];
        let reactions = constraints
            .iter()
            .map(|c| {
                let mut r = D::Vector::zero();
                for &a in &c.group {
                    for k in 0..D::N {
                        let i = a as usize * nd + k;
                        let cur = r.get(k);
                        r.set(k, cur + kx(i) - f[i]);
                    }
                }
                r
            })
            .collect();
        let support_reaction = self
            .supports
            .iter()
            .map(|&i| (kx(i) - f[i]).abs())
            .fold(0.0, Real::max);
        let mut displacement = Vec::with_capacity(n);
        let mut rotation = Vec::with_capacity(n);
        for a in 0..n {
            let (u, w) = model.motion_of(motion, a);
            displacement.push(u);
            rotation.push(w);
        }
        let energy = -0.5
            * internal
                .iter()
                .zip(motion)
                .map(|(f, u)| f * u)
                .sum::<Real>();
        let solve_seconds = t2.elapsed().as_secs_f64();
        Ok(StaticSolution {
            displacement,
            rotation,
            pairs,
            stresses,
            internal,
            reactions,
            support_reaction,
            energy,
            report: SolveReport {
                unknowns: self.free.len(),
                nonzeros: self.size().1,
                method: self.method(),
                residual,
                iterations,
                inner_iterations,
                iterative_times,
                assemble_seconds: self.assemble_seconds,
                factor_seconds: self.factor_seconds,
                reduce_seconds: self.reduce_seconds,
                solve_seconds,
            },
        })
    }
}

impl<D: Dim> LinearModel<D> {
    /// Solves the linear static problem: prescribed components of `constraints`, loads
    /// `loads`, every other component and every pivot free. The constraints must remove
    /// the rigid-body modes (an error names a free mode); see [`StaticProblem`] for
    /// automatic supports and for load steps on one factorization.
    pub fn solve_static(
        &self,
        constraints: &[Constraint],
        loads: &[Load],
    ) -> Result<StaticSolution<D>> {
        StaticProblem::new(self, constraints, FactorKind::Auto, false)?.solve(constraints, loads)
    }

    /// Prescribed value of every motion component (later constraints override earlier
    /// ones component by component).
    fn prescribed_values(&self, constraints: &[Constraint]) -> Result<Vec<Option<Real>>> {
        let nd = self.dofs_per_automaton();
        let nr = nd - D::N;
        let mut prescribed: Vec<Option<Real>> = vec![None; self.n_motion()];
        for c in constraints {
            check_group(&c.name, &c.group, self.len())?;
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
        Ok(prescribed)
    }

    /// The iterative solver of the reduced matrix `a[free, free]` whose unknowns are `free`
    /// (free motion components in automaton order, then the pivots): the automata as
    /// nodes, the rigid-body modes at the free motion components as near-nullspace.
    fn iterative_solver(
        &self,
        a: super::sparse::SparseMatrix,
        free: &[usize],
        opts: IterativeOptions,
    ) -> Result<IterativeSolver> {
        let nd = self.dofs_per_automaton();
        let nm = self.n_motion();
        let n_m = free.iter().take_while(|&&i| i < nm).count();
        let mut node_ptr = vec![0usize];
        for q in 1..n_m {
            if free[q] / nd != free[q - 1] / nd {
                node_ptr.push(q);
            }
        }
        if n_m > 0 {
            node_ptr.push(n_m);
        }
        let (centre, size) = self.centre_and_size();
        let modes = nd;
        let mut null = Vec::with_capacity(n_m * modes);
        for &i in &free[..n_m] {
            for m in 0..modes {
                null.push(self.rigid_mode_value(&centre, size, m, i));
            }
        }
        // Start space of a first solve: the affine fields (rigid modes and uniform
        // strains).
        let strains = D::N * (D::N + 1) / 2;
        let k = modes + strains;
        let mut space = Vec::with_capacity(n_m * k);
        for (q, &i) in free[..n_m].iter().enumerate() {
            space.extend_from_slice(&null[q * modes..(q + 1) * modes]);
            for m in 0..strains {
                space.push(self.strain_mode_value(&centre, size, m, i));
            }
        }
        Ok(
            IterativeSolver::new(a, free, n_m, node_ptr, &null, modes, opts)?
                .with_start_space(&space, k),
        )
    }

    /// Uniform-strain mode `m` (axis pairs `p <= q`, the diagonal ones first:
    /// `u_p = x_q`, `u_q = x_p` about the centroid, lengths scaled by the specimen
    /// size; rotations zero) evaluated at motion component `i`.
    fn strain_mode_value(&self, centre: &D::Vector, size: Real, m: usize, i: usize) -> Real {
        let nd = self.dofs_per_automaton();
        let (a, k) = (i / nd, i % nd);
        if k >= D::N {
            return 0.0;
        }
        let (p, q) = strain_axes(D::N, m);
        let rel = (self.positions[a] - *centre) * (1.0 / size);
        if k == p {
            rel.get(q)
        } else if k == q {
            rel.get(p)
        } else {
            0.0
        }
    }

    /// Rigid-body mode `m` (translations first, then rotations about the centroid,
    /// lengths scaled by the specimen size) evaluated at motion component `i`.
    fn rigid_mode_value(&self, centre: &D::Vector, size: Real, m: usize, i: usize) -> Real {
        let nd = self.dofs_per_automaton();
        let (a, k) = (i / nd, i % nd);
        if m < D::N {
            (k == m) as u8 as Real
        } else {
            let w = ang_basis::<D>(m - D::N);
            if k < D::N {
                let rel = (self.positions[a] - *centre) * (1.0 / size);
                D::ang_cross(&w, &rel).get(k)
            } else {
                w.get(k - D::N)
            }
        }
    }

    fn centre_and_size(&self) -> (D::Vector, Real) {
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
        (centre, size)
    }

    /// Eigen-decomposition of the Gram matrix of the rigid modes over the prescribed
    /// components: modes with a (relatively) zero eigenvalue are left free.
    fn free_rigid_modes(&self, mask: &[bool]) -> Vec<nalgebra::DVector<Real>> {
        let nd = self.dofs_per_automaton();
        let nmodes = nd;
        let (centre, size) = self.centre_and_size();
        let mut gram = nalgebra::DMatrix::<Real>::zeros(nmodes, nmodes);
        let mut row = vec![0.0; nmodes];
        for (i, _) in mask.iter().enumerate().filter(|(_, &m)| m) {
            for (m, v) in row.iter_mut().enumerate() {
                *v = self.rigid_mode_value(&centre, size, m, i);
            }
            for r in 0..nmodes {
                for c in 0..nmodes {
                    gram[(r, c)] += row[r] * row[c];
                }
            }
        }
        let eig = gram.symmetric_eigen();
        // Every mode has norm^2 >= n over all components; relative to that scale.
        let scale = self.len() as Real;
        (0..nmodes)
            .filter(|&m| eig.eigenvalues[m] <= 1e-10 * scale)
            .map(|m| eig.eigenvectors.column(m).into_owned())
            .collect()
    }

    /// Components of the automaton nearest the centroid that, held at zero, remove the
    /// rigid-body modes `mask` leaves free (greedy Gram-Schmidt on the mode values).
    fn supports_for_free_modes(&self, mask: &[bool]) -> Vec<usize> {
        let modes = self.free_rigid_modes(mask);
        if modes.is_empty() {
            return Vec::new();
        }
        let nd = self.dofs_per_automaton();
        let (centre, size) = self.centre_and_size();
        let a = (0..self.len())
            .min_by(|&p, &q| {
                let dp = (self.positions[p] - centre).norm();
                let dq = (self.positions[q] - centre).norm();
                dp.total_cmp(&dq)
            })
            .unwrap_or(0);
        // Row of component i: the free modes evaluated there.
        let rows: Vec<(usize, Vec<Real>)> = (0..nd)
            .map(|k| {
                let i = a * nd + k;
                let v = modes
                    .iter()
                    .map(|mv| {
                        (0..nd)
                            .map(|m| mv[m] * self.rigid_mode_value(&centre, size, m, i))
                            .sum()
                    })
                    .collect();
                (i, v)
            })
            .collect();
        let mut basis: Vec<Vec<Real>> = Vec::new();
        let mut chosen = Vec::new();
        let mut used = vec![false; nd];
        for _ in 0..modes.len() {
            let mut best = (0.0, usize::MAX, Vec::new());
            for (q, (_, v)) in rows.iter().enumerate() {
                if used[q] {
                    continue;
                }
                let mut r = v.clone();
                for b in &basis {
                    let c: Real = r.iter().zip(b).map(|(x, y)| x * y).sum();
                    r.iter_mut().zip(b).for_each(|(x, y)| *x -= c * y);
                }
                let nr: Real = r.iter().map(|x| x * x).sum::<Real>().sqrt();
                if nr > best.0 {
                    best = (nr, q, r);
                }
            }
            if best.1 == usize::MAX || best.0 < 1e-8 {
                break;
            }
            used[best.1] = true;
            chosen.push(rows[best.1].0);
            basis.push(best.2.iter().map(|x| x / best.0).collect());
        }
        chosen
    }

    /// Refuses a pattern of prescribed components that leaves a rigid-body mode
    /// (translation or rotation of the whole specimen) free.
    fn check_rigid_modes(&self, mask: &[bool]) -> Result<()> {
        let nr = self.dofs_per_automaton() - D::N;
        if let Some(v) = self.free_rigid_modes(mask).first() {
            let names = ["x", "y", "z"];
            let mut parts = Vec::new();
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
        Ok(())
    }
}

/// Axis pair `(p, q)`, `p <= q`, of uniform-strain mode `m` in `n` dimensions: the
/// `n` diagonal pairs first, then `(0, 1)`, `(0, 2)`, `(1, 2)`.
fn strain_axes(n: usize, m: usize) -> (usize, usize) {
    if m < n {
        return (m, m);
    }
    let mut k = n;
    for p in 0..n {
        for q in p + 1..n {
            if k == m {
                return (p, q);
            }
            k += 1;
        }
    }
    panic!("strain mode {m} out of range in {n} dimensions")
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
