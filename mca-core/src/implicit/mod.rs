//! Quasi-static implicit solution of the linear elastic MCA system on faer, and the
//! stable time step from the same matrix (issue 9; the exact check of issue 8).
//!
//! # What is linearised
//!
//! The explicit solver's force routine (formulation 2-4, 7) about the unstressed
//! reference configuration. With all pair forces zero there, the geometric terms
//! (rotation of the normals, change of the lever arms, tilt and twirl of stored
//! vectors) contribute nothing to first order, and the tangent is the material
//! stiffness alone. Unknowns per automaton: displacement `u` (`d` components) and
//! rotation `theta` (1 in 2D, 3 in 3D). For pair `k = (i, j)` with reference normal
//! `n`, `P = I - n n`, reference lever arms `q_i + q_j = r0`:
//!
//! * distance change `dr = n . (u_j - u_i)` (row `g`);
//! * sliding of the contact point including the spin terms (2.1),
//!   `dl = P (u_j - u_i) - (q_i theta_i + q_j theta_j) x n` (matrix `J`);
//! * relative rotation `dphi = theta_j - theta_i`, split into bending and twist (7.1).
//!
//! Pair forces: `sigma = dr / C + w_i c_i p_i + w_j c_j p_j` (3.4), `tau = dl / C`
//! (3.5), couple `m = k_b dphi_b + k_t dphi_t` (7.1); forces and torques (7.1) on the
//! reference lever arms. The pivots `p` solve (4.2),
//! `p_i (1 - c_i (sum_k a_ik w_ik + z)) - sum_k a_ik w_jk c_j p_j = sum_k a_ik dr_k / C_k`
//! with `a_ik = S_k q0_ik / (d_p Omega_i)` and `z = 1/3` for the virtual `zz` face of
//! plane strain (PE-3).
//!
//! # The pivot coupling: an augmented system, not an elimination
//!
//! The pivots are linear in the distance changes, `p = A^-1 B dr`, but `A^-1` is
//! **dense**: the pivot of one automaton depends on the distance changes of the whole
//! connected specimen (the chain `p_i <- p_j <- p_k ...` of (4.2) never stops; only its
//! weights decay). Eliminating the pivots exactly gives a dense stiffness, so the
//! pivots are kept as extra unknowns, one per automaton with `c != 0`, and the
//! augmented system is solved instead. Multiplying the pivot rows by
//! `-Lambda_i = -d_p Omega_i c_i / (2 G_i)` makes it symmetric:
//!
//! ```text
//! [ K_uu     K_up ] [u]   [f]      K_uu = sum_k (S/C) (g g^T + J^T J) + Phi^T M_phi Phi
//! [ K_up^T   -N   ] [p] = [0]      K_up[., i] = sum_k S_k w_ik c_i g_k
//!                                  N_ii = Lambda_i (1 - c_i z) - sum_k S_k C_k c_i^2 w_ik^2
//!                                  N_ij = -sum_k S_k C_k c_i w_ik c_j w_jk
//! ```
//!
//! (`Lambda_i a_ik / C_k = S_k c_i w_ik` is the identity behind the symmetry). The
//! stiffness of the motion is the Schur complement `K = K_uu + K_up N^-1 K_up^T`.
//!
//! **Symmetry.** `N` is symmetric for any materials and in every mode, PE-3 included
//! (the virtual face only adds to the diagonal), so `K` is symmetric for
//! heterogeneous specimens too: the answer to open question Q10 is *yes* for the
//! linearised law about an unstressed state (the elastic MCA is conservative). The
//! property tests check it against the explicit force routine, bimaterial with a
//! modulus contrast and mixed Poisson ratios included.
//!
//! **Factorization.** For `c > 0` (`nu > 0`) `N` is positive definite (diagonally
//! dominant because `c (f_i + z) < 1`), `K_uu` is positive definite once the
//! constraints remove the rigid-body modes, so the augmented matrix is symmetric
//! *quasi-definite*; such matrices have an `LDL^T` factorization without pivoting for
//! every symmetric ordering (Vanderbei 1995). For `c < 0` (`nu < 0`) the whole
//! augmented matrix is positive definite. The solver therefore uses faer's sparse
//! `LDL^T` (nested-dissection order for the static problem, AMD otherwise) on the
//! symmetrically equilibrated matrix, with iterative refinement, and falls back to
//! sparse `LU` only if `LDL^T` fails (possible in principle for specimens mixing
//! `nu > 0` and `nu < 0`, where `N` is indefinite).
//! Plain Cholesky (`LL^T`) does not apply: the matrix is indefinite.
//!
//! # API
//!
//! * [`LinearModel::new`] / [`LinearModel::from_solver_config`]: the constants of the
//!   linearised law of a [`crate::packing::Packing`] (same masses, inertias,
//!   compliances, weights and couple stiffnesses as the explicit solver);
//! * [`LinearModel::assemble`] -> [`Tangent`]: the augmented sparse matrix;
//!   [`Tangent::condensed_dense`] gives `K` itself for small systems;
//! * [`LinearModel::solve_static`] with [`Constraint`]s and [`Load`]s ->
//!   [`StaticSolution`]: displacements, rotations, pivots, pair forces, automaton
//!   stresses, reactions, stored energy;
//! * [`StaticProblem`]: one factorization for many load steps (same prescribed
//!   components, new values), optional statically determinate supports for the
//!   rigid-body modes the constraints leave free; the elimination order is a geometric
//!   nested dissection ([`LinearModel::nested_dissection`]);
//! * [`LinearModel::critical_time_step`]: `dt_crit = 2 / sqrt(lambda_max)` of
//!   `M^-1/2 K M^-1/2` by restarted Lanczos ([`largest_eigenvalue`]).
//!
//! ```
//! use mca_core::implicit::{Constraint, LinearModel};
//! use mca_core::material::{IsotropicElastic, StressMode};
//! use mca_core::math::D2;
//! use mca_core::packing::{Packing, PairGeometry};
//! use nalgebra::Vector2;
//!
//! // A 2 x 1 square-lattice bar of 1 mm automata, plane stress.
//! let a = 1e-3;
//! let packing = Packing::<D2> {
//!     lattice: "square".into(),
//!     spacing: a,
//!     thickness: a,
//!     positions: vec![Vector2::new(0.0, 0.0), Vector2::new(a, 0.0)],
//!     volumes: vec![a * a * a; 2],
//!     materials: vec![0; 2],
//!     pairs: vec![PairGeometry {
//!         i: 0,
//!         j: 1,
//!         area: a * a,
//!         q0: [a / 2.0; 2],
//!         face_inertia: a * a.powi(3) / 12.0,
//!         face_polar: 0.0,
//!     }],
//! };
//! let al = IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap();
//! let model = LinearModel::new(&packing, &[al], StressMode::PlaneStress, [1.0, 1.0]).unwrap();
//! let hold = Constraint::displacement("left", vec![0], vec![Some(0.0), Some(0.0)]).fix_rotation(1);
//! let pull = Constraint::displacement("right", vec![1], vec![Some(1e-7), Some(0.0)]).fix_rotation(1);
//! let sol = model.solve_static(&[hold, pull], &[]).unwrap();
//! // One pair of compliance C = a / 2G; both pivots equal p = a_ik sigma, a_ik = 1/4,
//! // so sigma = (2G u / a) 4 / (4 - c) with c = 2 nu / (1 + nu).
//! let (two_g, c) = (70e9 / 1.3, 0.6 / 1.3);
//! let expected = two_g * 1e-7 / a * 4.0 / (4.0 - c);
//! assert!((sol.pairs.sigma[0] - expected).abs() < 1e-9 * expected);
//! assert!((sol.stresses.pivot[0] - expected / 4.0).abs() < 1e-9 * expected);
//! ```

// Degree-of-freedom loops index several parallel arrays at once; index loops read
// closer to the formulas than zipped iterators here.
#![allow(clippy::needless_range_loop)]

mod assembly;
mod csr;
mod csr_blocks;
mod eigen;
pub mod iterative;
mod model;
mod ordering;
mod pcg;
mod precond_amg;
mod precond_jacobi;
mod sparse;
mod static_solve;
mod vector;

pub use eigen::{largest_eigenvalue, CriticalTimeStep, EigenEstimate, LanczosOptions};
pub use iterative::{
    IterativeOptions, IterativeReport, IterativeSolver, IterativeTimes, Preconditioner,
};
pub use model::{AutomatonStresses, LinearModel, LinearPair, PairForces, Tangent};
pub use sparse::{FactorKind, Factorization, SparseMatrix};
pub use static_solve::{
    Constraint, LinearSolver, Load, SolveReport, StaticProblem, StaticSolution, AUTO_ITERATIVE_2D,
    AUTO_ITERATIVE_3D,
};

#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_iterative;
