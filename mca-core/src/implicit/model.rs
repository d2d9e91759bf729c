//! [`LinearModel`]: the elastic MCA law linearised about the unstressed reference
//! configuration, and its assembly into the augmented sparse tangent [`Tangent`].

use super::sparse::{FactorKind, Factorization, SparseMatrix};
use crate::error::{Error, Result};
use crate::material::{IsotropicElastic, SplitConstants, StressMode};
use crate::math::{Dim, Real, SymTensor, VectorSpace};
use crate::packing::Packing;
use crate::response::ResponseFunction;
use crate::solver::SolverConfig;
use rayon::prelude::*;

/// Constants of one pair of the linearised law (formulation 2, 3.4, 7.2), with the
/// reference geometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearPair<D: Dim> {
    /// The two automata `[i, j]`, `i < j`.
    pub ij: [u32; 2],
    /// Reference unit normal from `i` to `j`.
    pub normal: D::Vector,
    /// Face area `S`, m^2.
    pub area: Real,
    /// Reference distances to the face `[q0_ij, q0_ji]` (pivot weights, compliance), m.
    pub q0: [Real; 2],
    /// Lever arms of the contact point `[q_ij, q_ji]` at the reference distance (the
    /// explicit solver's initial `lever`, `r0 - lever`), m.
    pub lever: [Real; 2],
    /// Pair compliance `C = q0_i / 2G_i + q0_j / 2G_j`, m/Pa.
    pub compliance: Real,
    /// Series weights `[w_i, w_j]`, `w_k = q0_k / (2 G_k C)`.
    pub weight: [Real; 2],
    /// Bending and torsion stiffness `[k_b, k_t]` (7.1), N m/rad.
    pub couple_stiffness: [Real; 2],
}

/// The linearised elastic MCA system of a packing: everything the assembly, the static
/// solve and the stable-time-step estimate need, computed from the packing, the
/// material table and the stress mode exactly as [`crate::solver::Solver::new`] does.
///
/// Degrees of freedom: automaton `a` owns the `D::N` displacement components followed
/// by the rotation components (1 in 2D, 3 in 3D) at `a * dofs_per_automaton()`; the
/// motion vector is `n * dofs_per_automaton()` long.
#[derive(Clone, Debug)]
pub struct LinearModel<D: Dim> {
    /// Stress mode.
    pub mode: StressMode,
    /// Reference positions, m.
    pub positions: Vec<D::Vector>,
    /// Cell volumes `Omega`, m^3.
    pub volume: Vec<Real>,
    /// Masses, kg.
    pub mass: Vec<Real>,
    /// Scalar moments of inertia, kg m^2.
    pub inertia: Vec<Real>,
    /// Material id of each automaton.
    pub material: Vec<u16>,
    /// Split constants of each material in `mode`.
    pub consts: Vec<SplitConstants>,
    /// Pairs.
    pub pairs: Vec<LinearPair<D>>,
    /// Pairs of each automaton in compressed-row form, `2 * pair + side`.
    pub incidence: crate::solver::Incidence,
}

/// The assembled augmented tangent of a [`LinearModel`].
///
/// Unknowns: the motion vector (`n_motion` entries, layout of [`LinearModel`]) followed
/// by one pivot increment (Pa) for every automaton with `c != 0`. Block form
/// `[[K_uu, K_up], [K_up^T, -N]]`, symmetric; `K_uu u + K_up p` is minus the internal
/// force, the pivot rows are (4.2) multiplied by `-Lambda_i = -d_p Omega_i c_i / 2G_i`.
/// The stiffness of the motion alone is the Schur complement
/// `K = K_uu + K_up N^-1 K_up^T`.
#[derive(Clone, Debug)]
pub struct Tangent {
    /// The augmented matrix, both triangles stored.
    pub matrix: SparseMatrix,
    /// Number of motion unknowns.
    pub n_motion: usize,
    /// Pivot unknown of each automaton (`u32::MAX`: none, the automaton has `c = 0` and
    /// its pivot does not enter any force).
    pub pivot_slot: Vec<u32>,
}

/// Pair quantities of a linear solution: the same fields as the explicit solver's
/// [`crate::solver::Pairs`] `sigma`, `tau`, `couple`.
#[derive(Clone, Debug)]
pub struct PairForces<D: Dim> {
    /// Normal specific force on `i` along `+n`, Pa.
    pub sigma: Vec<Real>,
    /// Tangential specific force on `i`, Pa.
    pub tau: Vec<D::Vector>,
    /// Couple on `i`, N m.
    pub couple: Vec<D::AngVector>,
}

/// Average stress of each automaton (formulation 5.1) of a linear solution.
#[derive(Clone, Debug)]
pub struct AutomatonStresses<D: Dim> {
    /// Symmetric part, Pa (`zz` is `sigma_zz` of plane strain).
    pub stress: Vec<D::Sym>,
    /// Axial vector of the skew part, Pa.
    pub skew: Vec<D::AngVector>,
    /// Pivot mean stress, Pa.
    pub pivot: Vec<Real>,
}

#[inline]
pub(super) fn vec_basis<D: Dim>(k: usize) -> D::Vector {
    let mut v = D::Vector::zero();
    v.set(k, 1.0);
    v
}

#[inline]
pub(super) fn ang_basis<D: Dim>(k: usize) -> D::AngVector {
    let mut v = D::AngVector::zero();
    v.set(k, 1.0);
    v
}

impl<D: Dim> LinearModel<D> {
    /// From a packing, a material table, the stress mode and the couple factors
    /// `[beta_b, beta_t]` (formulation 7.2).
    pub fn new(
        packing: &Packing<D>,
        materials: &[IsotropicElastic],
        mode: StressMode,
        couple_factors: [Real; 2],
    ) -> Result<Self> {
        if (D::N == 3) != (mode == StressMode::ThreeD) {
            return Err(Error::Invalid {
                what: "mode".into(),
                why: format!(
                    "stress mode {} does not fit a {} scene",
                    mode.name(),
                    D::NAME
                ),
            });
        }
        if packing.is_empty() {
            return Err(Error::Invalid {
                what: "specimen".into(),
                why: "the specimen holds no automaton".into(),
            });
        }
        let mut consts = Vec::with_capacity(materials.len());
        for (m, e) in materials.iter().enumerate() {
            e.validate().map_err(|err| Error::Invalid {
                what: format!("materials[{m}]"),
                why: err.to_string(),
            })?;
            consts.push(e.split(mode));
        }
        if let Some(&bad) = packing
            .materials
            .iter()
            .find(|&&m| m as usize >= materials.len())
        {
            return Err(Error::Invalid {
                what: "material id".into(),
                why: format!(
                    "an automaton uses material {bad}, but only {} are defined",
                    materials.len()
                ),
            });
        }
        let density: Vec<Real> = consts.iter().map(|c| c.density).collect();
        let mass = packing.masses(&density);
        let inertia = packing.inertias(&mass);
        let mut pairs = Vec::with_capacity(packing.pairs.len());
        let mut ij = Vec::with_capacity(packing.pairs.len());
        for g in &packing.pairs {
            let (i, j) = (g.i as usize, g.j as usize);
            let d = packing.positions[j] - packing.positions[i];
            let r = d.norm();
            let ci = &consts[packing.materials[i] as usize];
            let cj = &consts[packing.materials[j] as usize];
            let si = g.q0[0] / ci.two_g;
            let sj = g.q0[1] / cj.two_g;
            let c = si + sj;
            let lever_i = g.q0[0] * r / (g.q0[0] + g.q0[1]);
            pairs.push(LinearPair {
                ij: [g.i, g.j],
                normal: d * (1.0 / r),
                area: g.area,
                q0: g.q0,
                lever: [lever_i, r - lever_i],
                compliance: c,
                weight: [si / c, sj / c],
                couple_stiffness: [
                    couple_factors[0] * g.face_inertia / c,
                    couple_factors[1] * g.face_polar / c,
                ],
            });
            ij.push([g.i, g.j]);
        }
        let incidence = crate::solver::Incidence::new(packing.len(), &ij);
        Ok(LinearModel {
            mode,
            positions: packing.positions.clone(),
            volume: packing.volumes.clone(),
            mass,
            inertia,
            material: packing.materials.clone(),
            consts,
            pairs,
            incidence,
        })
    }

    /// The model of the scene an explicit solver would run: materials of `response`,
    /// mode and couple factors of `config`.
    pub fn from_solver_config<R: ResponseFunction<D>>(
        packing: &Packing<D>,
        response: &R,
        config: &SolverConfig,
    ) -> Result<Self> {
        let materials: Vec<IsotropicElastic> = (0..response.materials())
            .map(|m| *response.elastic(m as u16))
            .collect();
        Self::new(packing, &materials, config.mode, config.couple_factors)
    }

    /// Number of automata.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there is no automaton.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Degrees of freedom per automaton: 3 in 2D, 6 in 3D.
    pub fn dofs_per_automaton(&self) -> usize {
        D::N + D::AngVector::len()
    }

    /// Length of the motion vector.
    pub fn n_motion(&self) -> usize {
        self.len() * self.dofs_per_automaton()
    }

    /// Split constants of automaton `a`.
    #[inline]
    pub fn constants(&self, a: usize) -> &SplitConstants {
        &self.consts[self.material[a] as usize]
    }

    /// Diagonal of the mass matrix (masses on translations, inertias on rotations).
    pub fn mass_diagonal(&self) -> Vec<Real> {
        let nd = self.dofs_per_automaton();
        let mut m = vec![0.0; self.n_motion()];
        for a in 0..self.len() {
            for k in 0..nd {
                m[a * nd + k] = if k < D::N {
                    self.mass[a]
                } else {
                    self.inertia[a]
                };
            }
        }
        m
    }

    /// `z = 1/3` for the virtual `zz` face of plane strain (PE-3), else 0 (4.2).
    pub(super) fn zz_share(&self) -> Real {
        if self.mode.has_virtual_zz() {
            1.0 / 3.0
        } else {
            0.0
        }
    }

    /// Operators of pair `k` on its local vector `[u_i, theta_i, u_j, theta_j]`
    /// (length `2 nd`): the distance change row `g` (`dr = g x`), the sliding matrix
    /// `J` (`dl = J x`, `D::N` rows) and the couple stiffness applied to the relative
    /// rotation, as the local matrix `Phi^T M Phi` (`2 nd x 2 nd`, row-major).
    pub(super) fn pair_operators(&self, k: usize) -> (Vec<Real>, Vec<Vec<Real>>, Vec<Real>) {
        let nd = self.dofs_per_automaton();
        let nr = nd - D::N;
        let p = &self.pairs[k];
        let n = p.normal;
        let m = 2 * nd;
        let mut g = vec![0.0; m];
        let mut jac = vec![vec![0.0; m]; D::N];
        for c in 0..D::N {
            let e = vec_basis::<D>(c);
            let ne = n.get(c);
            g[c] = -ne;
            g[nd + c] = ne;
            let pe = e - n * ne;
            for (r, row) in jac.iter_mut().enumerate() {
                row[c] = -pe.get(r);
                row[nd + c] = pe.get(r);
            }
        }
        for c in 0..nr {
            let e = ang_basis::<D>(c);
            let s = D::ang_cross(&e, &n);
            for (r, row) in jac.iter_mut().enumerate() {
                row[D::N + c] = -s.get(r) * p.lever[0];
                row[nd + D::N + c] = -s.get(r) * p.lever[1];
            }
        }
        // Couple stiffness M on the relative rotation: M v = kb (v - tw v) + kt tw v.
        let [kb, kt] = p.couple_stiffness;
        let mut mphi = vec![0.0; nr * nr];
        for c in 0..nr {
            let e = ang_basis::<D>(c);
            let tw = D::ang_from_axis(&n, D::ang_along(&e, &n));
            let col = (e - tw) * kb + tw * kt;
            for r in 0..nr {
                mphi[r * nr + c] = col.get(r);
            }
        }
        let mut kphi = vec![0.0; m * m];
        // Phi = [0, -I, 0, I] on the rotation slots.
        let slot = |side: usize, c: usize| side * nd + D::N + c;
        for si in 0..2 {
            for sj in 0..2 {
                let sign = if si == sj { 1.0 } else { -1.0 };
                for r in 0..nr {
                    for c in 0..nr {
                        kphi[slot(si, r) * m + slot(sj, c)] += sign * mphi[r * nr + c];
                    }
                }
            }
        }
        (g, jac, kphi)
    }

    /// Pivot unknown slots: one per automaton with `c != 0`.
    pub(super) fn pivot_slots(&self) -> (Vec<u32>, usize) {
        let mut slot = vec![u32::MAX; self.len()];
        let mut np = 0usize;
        for (a, s) in slot.iter_mut().enumerate() {
            if self.constants(a).c != 0.0 {
                *s = np as u32;
                np += 1;
            }
        }
        (slot, np)
    }

    /// Distance change, sliding and relative rotation of pair `k` for the motion
    /// vector `x` (linearised kinematics, formulation 2).
    pub fn pair_kinematics(&self, k: usize, x: &[Real]) -> (Real, D::Vector, D::AngVector) {
        let nd = self.dofs_per_automaton();
        let p = &self.pairs[k];
        let n = p.normal;
        let (ui, wi) = self.motion_of(x, p.ij[0] as usize);
        let (uj, wj) = self.motion_of(x, p.ij[1] as usize);
        let du = uj - ui;
        let dr = n.dot(&du);
        let spin = wi * p.lever[0] + wj * p.lever[1];
        let dl = (du - n * dr) - D::ang_cross(&spin, &n);
        let _ = nd;
        (dr, dl, wj - wi)
    }

    /// Displacement and rotation of automaton `a` in the motion vector `x`.
    pub fn motion_of(&self, x: &[Real], a: usize) -> (D::Vector, D::AngVector) {
        let nd = self.dofs_per_automaton();
        let mut u = D::Vector::zero();
        let mut w = D::AngVector::zero();
        for k in 0..D::N {
            u.set(k, x[a * nd + k]);
        }
        for k in 0..nd - D::N {
            w.set(k, x[a * nd + D::N + k]);
        }
        (u, w)
    }

    /// Pair forces for a motion vector `x` and the pivots `pivot` (Pa, one per automaton)
    /// of a linear solution: `sigma = dr / C + w_i c_i p_i + w_j c_j p_j`,
    /// `tau = dl / C`, couple `k_b phi_b + k_t phi_t`.
    pub fn pair_forces(&self, x: &[Real], pivot: &[Real]) -> PairForces<D> {
        let each = |k: usize| {
            let p = &self.pairs[k];
            let (dr, dl, dphi) = self.pair_kinematics(k, x);
            let [i, j] = [p.ij[0] as usize, p.ij[1] as usize];
            let s = dr / p.compliance
                + p.weight[0] * self.constants(i).c * pivot[i]
                + p.weight[1] * self.constants(j).c * pivot[j];
            let n = p.normal;
            let twist = D::ang_from_axis(&n, D::ang_along(&dphi, &n));
            let [kb, kt] = p.couple_stiffness;
            (
                s,
                (dl * (1.0 / p.compliance), (dphi - twist) * kb + twist * kt),
            )
        };
        let (sigma, (tau, couple)) = (0..self.pairs.len()).into_par_iter().map(each).unzip();
        PairForces { sigma, tau, couple }
    }

    /// Internal forces and torques (the generalised force vector, motion layout) of
    /// pair forces, with the reference lever arms (formulation 7.1). Each automaton
    /// sums its pairs in pair order (automata in parallel).
    pub fn internal_forces(&self, f: &PairForces<D>) -> Vec<Real> {
        let nd = self.dofs_per_automaton();
        let mut out = vec![0.0; self.n_motion()];
        out.par_chunks_mut(nd).enumerate().for_each(|(a, out)| {
            for &e in self.incidence.of(a) {
                let (k, side) = ((e >> 1) as usize, (e & 1) as usize);
                let p = &self.pairs[k];
                let n = p.normal;
                let st = f.tau[k] * p.area;
                let fk = n * (f.sigma[k] * p.area) + st;
                let sign = if side == 0 { 1.0 } else { -1.0 };
                let t = D::cross(&(n * p.lever[side]), &st) + f.couple[k] * sign;
                for c in 0..D::N {
                    out[c] += sign * fk.get(c);
                }
                for c in 0..nd - D::N {
                    out[D::N + c] += t.get(c);
                }
            }
        });
        out
    }

    /// Average stresses (5.1, reference `q0`, `S`, `Omega`) of pair forces; `pivot`
    /// gives `sigma_zz = c p` of plane strain. The pivot of the result is recomputed
    /// from the stress (`tr / 3`, or the in-plane trace / 2 in plane stress), as the
    /// explicit solver's gather does.
    pub fn stresses(&self, f: &PairForces<D>, pivot: &[Real]) -> AutomatonStresses<D> {
        let each = |a: usize| {
            let mut stress = D::Sym::default();
            let mut skew = D::AngVector::zero();
            for &e in self.incidence.of(a) {
                let (k, side) = ((e >> 1) as usize, (e & 1) as usize);
                let p = &self.pairs[k];
                let nrm = p.normal;
                let fv = nrm * f.sigma[k] + f.tau[k];
                let wgt = p.area * p.q0[side] / self.volume[a];
                stress += D::sym_dyad(&nrm, &fv) * wgt;
                skew -= D::cross(&nrm, &fv) * (0.5 * wgt);
            }
            if self.mode.has_virtual_zz() {
                stress.set_zz(self.constants(a).c * pivot[a]);
            }
            let pv = match self.mode {
                StressMode::PlaneStress => 0.5 * stress.kinematic_trace(),
                _ => stress.trace() / 3.0,
            };
            (stress, (skew, pv))
        };
        let (stress, (skew, pivot)) = (0..self.len()).into_par_iter().map(each).unzip();
        AutomatonStresses {
            stress,
            skew,
            pivot,
        }
    }

    /// Pivots of automata without a pivot unknown (`c = 0`) from the pair normal forces
    /// by (4.1): they enter no force, but are part of the output.
    pub(super) fn fill_free_pivots(&self, pivot_slot: &[u32], x: &[Real], pivot: &mut [Real]) {
        let dp = self.mode.pivot_dim();
        for a in 0..self.len() {
            if pivot_slot[a] != u32::MAX {
                continue;
            }
            let mut s = 0.0;
            for &e in self.incidence.of(a) {
                let k = (e >> 1) as usize;
                let side = (e & 1) as usize;
                let p = &self.pairs[k];
                let (dr, _, _) = self.pair_kinematics(k, x);
                let [i, j] = [p.ij[0] as usize, p.ij[1] as usize];
                let sigma = dr / p.compliance
                    + p.weight[0] * self.constants(i).c * pivot[i]
                    + p.weight[1] * self.constants(j).c * pivot[j];
                s += p.area * p.q0[side] / (dp * self.volume[a]) * sigma;
            }
            pivot[a] = s;
        }
    }
}

impl Tangent {
    /// Number of pivot unknowns.
    pub fn n_pivot(&self) -> usize {
        self.matrix.n - self.n_motion
    }

    /// The stiffness of the motion alone, `K = K_uu - K_up A_pp^-1 K_pu` (the pivots
    /// eliminated exactly), as a dense row-major `n_motion x n_motion` matrix. For small
    /// systems (tests, eigenvalue checks): cost `O(n_motion^2 n_pivot)`.
    pub fn condensed_dense(&self) -> Result<Vec<Vec<Real>>> {
        let nm = self.n_motion;
        let np = self.n_pivot();
        let a = &self.matrix;
        let mut k = vec![vec![0.0; nm]; nm];
        for c in 0..nm {
            for e in a.col_ptr[c]..a.col_ptr[c + 1] {
                let r = a.row_idx[e];
                if r < nm {
                    k[r][c] += a.values[e];
                }
            }
        }
        if np == 0 {
            return Ok(k);
        }
        let pivots: Vec<usize> = (nm..nm + np).collect();
        let app = a.principal(&pivots);
        let fact = Factorization::new(&app, FactorKind::Auto)?;
        // Column c of K_pu, solved, then K_up times it.
        let mut row_pos = vec![usize::MAX; a.n];
        for (q, &i) in pivots.iter().enumerate() {
            row_pos[i] = q;
        }
        let mut motion_pos = vec![usize::MAX; a.n];
        for (i, m) in motion_pos.iter_mut().enumerate().take(nm) {
            *m = i;
        }
        for c in 0..nm {
            let mut col = vec![0.0; np];
            a.mul_sub_add(&row_pos, &[c], &[1.0], &mut col);
            if col.iter().all(|v| *v == 0.0) {
                continue;
            }
            let (y, _) = fact.solve_refined(&app, &col, 2);
            let mut ky = vec![0.0; nm];
            a.mul_sub_add(&motion_pos, &pivots, &y, &mut ky);
            for r in 0..nm {
                k[r][c] -= ky[r];
            }
        }
        Ok(k)
    }
}
