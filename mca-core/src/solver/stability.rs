//! The exact critical time step of a small system (formulation 10.2): the largest
//! eigenfrequency of the linearised explicit solver, from a stiffness assembled by
//! finite differences of the force routine itself.
//!
//! Column `k` of the stiffness `K` (units N/m, N/rad, N m/m, N m/rad) is the negated
//! force and torque response of a fresh, unstressed solver to one step in which only
//! degree of freedom `k` moves by a small amount `e` (velocity or spin `e / dt`): the
//! step's drift displaces it by `e`, the pair kinematics see the distance change, the
//! sliding and the relative rotation of that displacement, the converged pivot solve
//! and the pair laws run as in any step, and the gathered forces and torques are
//! `-K e_k e` up to the geometric terms of order `e / r0`. Velocity Verlet is stable
//! iff `omega dt < 2` for every mode, so `dt_crit = 2 / omega_max` with `omega_max^2`
//! the largest eigenvalue of `M^-1/2 K M^-1/2` (masses for translations, inertias for
//! rotations). The cost is one solver step per degree of freedom and a dense symmetric
//! eigen-decomposition: meant for systems of a few hundred automata (tests, `mca
//! verify --stability`, set-up checks of heterogeneous specimens).

use super::{MeanStressScheme, Solver, SolverConfig};
use crate::error::{Error, Result};
use crate::math::{Dim, Real, VectorSpace};
use crate::packing::Packing;
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use nalgebra::DMatrix;

/// Result of [`critical_time_step`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriticalStep {
    /// Largest angular eigenfrequency of the linearised system, rad/s.
    pub omega_max: Real,
    /// Critical time step `2 / omega_max`, s.
    pub dt_crit: Real,
    /// `max |K - K^T| / max |K|` of the mass-scaled stiffness: zero for a conservative
    /// law up to the finite-difference error (about the probe size, 1e-7).
    pub asymmetry: Real,
    /// Whether the largest-frequency mode is mostly rotational (more than half of its
    /// mass-scaled norm on the spins).
    pub rotational: bool,
    /// Number of degrees of freedom.
    pub dofs: usize,
}

/// Relative probe size `e / r0`.
const PROBE: Real = 1e-7;

/// Largest system [`critical_time_step`] accepts, degrees of freedom.
pub const MAX_DOFS: usize = 3000;

/// Exact critical time step of the elastic solver on `packing` (see the module
/// documentation). The pivot is solved to 1e-13 whatever `config` says; damping is
/// switched off; the time step of `config` only scales the probe velocities.
pub fn critical_time_step<D, R, S>(
    packing: &Packing<D>,
    response: &R,
    criterion: &S,
    config: SolverConfig,
) -> Result<CriticalStep>
where
    D: Dim,
    R: ResponseFunction<D> + Clone,
    S: SwitchingCriterion<D> + Clone,
{
    let n = packing.len();
    let na = D::AngVector::len();
    let per = D::N + na;
    let dofs = n * per;
    if dofs > MAX_DOFS {
        return Err(Error::Invalid {
            what: "specimen".into(),
            why: format!(
                "{dofs} degrees of freedom; the dense eigen check takes at most {MAX_DOFS}"
            ),
        });
    }
    let mut cfg = config;
    cfg.mean_stress = MeanStressScheme::Converged {
        tol: 1e-13,
        max_sweeps: 5000,
    };
    cfg.damping = Default::default();
    cfg.check_every = 0;
    let fresh = || Solver::new(packing, response.clone(), criterion.clone(), cfg);
    let probe = fresh()?;
    let r0 = (0..probe.pairs.len())
        .map(|k| probe.pairs.reference_distance(k, &probe.automata.ref_pos))
        .fold(Real::INFINITY, Real::min);
    let e = PROBE * r0;
    let dt = cfg.dt;
    // Mass-scaling factors 1/sqrt(m) and 1/sqrt(J).
    let mut scale = vec![0.0; dofs];
    for a in 0..n {
        for c in 0..D::N {
            scale[a * per + c] = probe.automata.inv_mass[a].sqrt();
        }
        for c in 0..na {
            scale[a * per + D::N + c] = 1.0 / probe.automata.inertia[a].sqrt();
        }
    }
    let mut k = DMatrix::<Real>::zeros(dofs, dofs);
    for col in 0..dofs {
        let mut s = fresh()?;
        let (a, c) = (col / per, col % per);
        if c < D::N {
            s.automata.vel[a].set(c, e / dt);
        } else {
            s.automata.angvel[a].set(c - D::N, e / dt);
        }
        s.advance()?;
        for b in 0..n {
            for r in 0..D::N {
                k[(b * per + r, col)] = -s.automata.force[b].get(r) / e;
            }
            for r in 0..na {
                k[(b * per + D::N + r, col)] = -s.automata.torque[b].get(r) / e;
            }
        }
    }
    for r in 0..dofs {
        for c in 0..dofs {
            k[(r, c)] *= scale[r] * scale[c];
        }
    }
    let big = k.iter().fold(0.0, |m: Real, v| m.max(v.abs()));
    let mut asym: Real = 0.0;
    for r in 0..dofs {
        for c in 0..r {
            asym = asym.max((k[(r, c)] - k[(c, r)]).abs());
        }
    }
    let sym = (&k + k.transpose()) * 0.5;
    let eig = sym.symmetric_eigen();
    let (imax, lmax) = eig.eigenvalues.iter().cloned().enumerate().fold(
        (0, Real::NEG_INFINITY),
        |(bi, bv), (i, v)| {
            if v > bv {
                (i, v)
            } else {
                (bi, bv)
            }
        },
    );
    if !(lmax.is_finite() && lmax > 0.0) {
        return Err(Error::Invalid {
            what: "specimen".into(),
            why: format!("the linearised system has no positive eigenvalue ({lmax:e})"),
        });
    }
    let mode = eig.eigenvectors.column(imax);
    let spin: Real = (0..dofs)
        .filter(|i| i % per >= D::N)
        .map(|i| mode[i] * mode[i])
        .sum();
    let omega_max = lmax.sqrt();
    Ok(CriticalStep {
        omega_max,
        dt_crit: 2.0 / omega_max,
        asymmetry: asym / big,
        rotational: spin > 0.5,
        dofs,
    })
}

/// The stable time step estimate and where it comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepEstimate {
    /// Estimated stable limit `2 / omega_i` of the stiffest automaton, s.
    pub dt: Real,
    /// That automaton.
    pub automaton: usize,
    /// Share of the rotational modes (spins and couples) in its `omega_i^2`.
    pub rotational_share: Real,
}

/// Stable time step estimate from the stiffest automaton (formulation 10.2, extended
/// to the rotational modes), s.
///
/// Per automaton `i`, a Gershgorin-type bound on the squared eigenfrequencies of its
/// rows of the mass-scaled stiffness, summed over the three kinds of motion:
///
/// * translation: each pair has normal and tangential stiffness `k = S / C` (N/m):
///   `omega_T^2 = sum_j k (1 / m_i + 1 / sqrt(m_i m_j))`;
/// * rotation, through the shear law (sliding `(q_i theta_i + q_j theta_j) x n`,
///   stiffness `k (I - n n)`) and the couples (`k_b (I - n n) + k_t n n` on
///   `theta_j - theta_i`): Gershgorin on the rotational rows,
///   `omega_R^2 = lambda_max(sum_j (k q_i^2 + k_b) (I - n n) + k_t n n) / J_i +
///   sum_j max(|k q_i q_j - k_b|, k_t) / sqrt(J_i J_j)` (in 2D the rotation is about
///   `z` only and the projector is 1); the shear and bending terms couple the two
///   spins with opposite signs, so their off-diagonal parts partly cancel.
///
/// `omega_i^2 = omega_T^2 + omega_R^2` (the translation-rotation coupling of free
/// surfaces is covered by the sum).
///
/// The mean-stress coupling is left out: its modes are the long-wave volumetric ones,
/// well below these (measured: the critical mode of every lattice, for `nu` from
/// -0.49 to 0.49, is rotational or shear-like and scales with `G`, not with `c_P`).
/// For identical automata of a lattice interior `omega_R^2 = 4 G Omega / J`, the exact
/// frequency of the uniform co-rotation mode, which is the critical mode of the
/// periodic lattices of formulation 10.2 (it reproduces their 0.764, 0.697, 0.764 and
/// 0.654). Measured against the exact critical step of small free specimens, the
/// estimate is 0.72-0.80 of it for every lattice (tests `stable_dt`).
#[allow(clippy::too_many_arguments)]
pub fn estimate_from<D: Dim>(
    ij: &[[u32; 2]],
    area: &[Real],
    q0: &[[Real; 2]],
    normal: &[D::Vector],
    compliance: &[Real],
    couple_stiffness: &[[Real; 2]],
    mass: &[Real],
    inertia: &[Real],
) -> StepEstimate {
    estimate_from_extra::<D>(
        ij,
        area,
        q0,
        normal,
        compliance,
        couple_stiffness,
        mass,
        inertia,
        ExtraStiffness::default(),
    )
}

/// Stiffness of supports that have no partner automaton (rigid bodies), per automaton:
/// empty slices for none.
#[derive(Clone, Copy, Debug, Default)]
pub struct ExtraStiffness<'a> {
    /// Largest translational stiffness, N/m.
    pub translation: &'a [Real],
    /// Rotational stiffness, N m/rad.
    pub rotation: &'a [Real],
}

/// [`estimate_from`] with the stiffness of rigid supports added to each automaton's
/// rows (a rigid partner has no off-diagonal term).
#[allow(clippy::too_many_arguments)]
pub fn estimate_from_extra<D: Dim>(
    ij: &[[u32; 2]],
    area: &[Real],
    q0: &[[Real; 2]],
    normal: &[D::Vector],
    compliance: &[Real],
    couple_stiffness: &[[Real; 2]],
    mass: &[Real],
    inertia: &[Real],
    extra: ExtraStiffness<'_>,
) -> StepEstimate {
    use crate::math::SymTensor;
    let n = mass.len();
    let mut trans = vec![0.0; n];
    // Rotational rows: diagonal block `iso I - sum_j t_j n n`, off-diagonal norms.
    let mut iso = vec![0.0; n];
    for (a, k) in extra.translation.iter().enumerate().take(n) {
        trans[a] += k / mass[a];
    }
    for (a, k) in extra.rotation.iter().enumerate().take(n) {
        iso[a] += k;
    }
    let mut tens = vec![D::Sym::default(); n];
    let mut off = vec![0.0; n];
    for k in 0..ij.len() {
        let [i, j] = ij[k];
        let (i, j) = (i as usize, j as usize);
        let s = area[k] / compliance[k];
        let [qi, qj] = q0[k];
        let nn = D::sym_dyad(&normal[k], &normal[k]);
        let [kb, kt] = couple_stiffness[k];
        for (a, b, qa, qb) in [(i, j, qi, qj), (j, i, qj, qi)] {
            if a >= n {
                continue;
            }
            let mb = if b < n { mass[b] } else { mass[a] };
            let jb = if b < n { inertia[b] } else { inertia[a] };
            trans[a] += s * (1.0 / mass[a] + 1.0 / (mass[a] * mb).sqrt());
            // Shear law: sliding (q_a theta_a + q_b theta_b) x n, stiffness s (I - n n);
            // bending couple k_b (I - n n) and twist couple k_t n n on theta_b - theta_a.
            let d = s * qa * qa + kb;
            iso[a] += d;
            tens[a] += nn * (d - kt);
            let cross = (s * qa * qb - kb).abs().max(kt);
            off[a] += cross / (inertia[a] * jb).sqrt();
        }
    }
    let mut best = StepEstimate {
        dt: Real::INFINITY,
        automaton: 0,
        rotational_share: 0.0,
    };
    for a in 0..n {
        let lmin = if D::N == 3 {
            tens[a]
                .principal()
                .iter()
                .cloned()
                .fold(Real::INFINITY, Real::min)
        } else {
            0.0
        };
        let rot = (iso[a] - lmin) / inertia[a] + off[a];
        let w2 = trans[a] + rot;
        if w2 > 0.0 {
            let dt = 2.0 / w2.sqrt();
            if dt < best.dt {
                best = StepEstimate {
                    dt,
                    automaton: a,
                    rotational_share: rot / w2,
                };
            }
        }
    }
    best
}

/// [`estimate_from`] for a packing and its materials (the constants the solver would
/// use: masses, inertias, pair compliances, couple stiffnesses with `couple_factors`).
pub fn estimate_stable_step<D: Dim>(
    packing: &Packing<D>,
    materials: &[crate::material::IsotropicElastic],
    couple_factors: [Real; 2],
) -> StepEstimate {
    packing_estimate(packing, materials, couple_factors, None)
}

/// [`estimate_stable_step`] of a scene with rigid bodies in stress mode `mode`: every
/// automaton counts as touching one ([`super::rigid::stiffness_rows`]).
pub fn estimate_stable_step_rigid<D: Dim>(
    packing: &Packing<D>,
    materials: &[crate::material::IsotropicElastic],
    couple_factors: [Real; 2],
    mode: crate::material::StressMode,
) -> StepEstimate {
    packing_estimate(packing, materials, couple_factors, Some(mode))
}

fn packing_estimate<D: Dim>(
    packing: &Packing<D>,
    materials: &[crate::material::IsotropicElastic],
    couple_factors: [Real; 2],
    rigid: Option<crate::material::StressMode>,
) -> StepEstimate {
    let density: Vec<Real> = materials.iter().map(|m| m.density).collect();
    let mass = packing.masses(&density);
    let inertia = packing.inertias(&mass);
    let m = packing.pairs.len();
    let (mut ij, mut area, mut q0, mut normal) = (
        Vec::with_capacity(m),
        Vec::with_capacity(m),
        Vec::with_capacity(m),
        Vec::with_capacity(m),
    );
    let (mut compliance, mut couple) = (Vec::with_capacity(m), Vec::with_capacity(m));
    for g in &packing.pairs {
        let d = packing.positions[g.j as usize] - packing.positions[g.i as usize];
        let gi = materials[packing.materials[g.i as usize] as usize].shear();
        let gj = materials[packing.materials[g.j as usize] as usize].shear();
        let c = g.q0[0] / (2.0 * gi) + g.q0[1] / (2.0 * gj);
        ij.push([g.i, g.j]);
        area.push(g.area);
        q0.push(g.q0);
        normal.push(d * (1.0 / d.norm()));
        compliance.push(c);
        couple.push([
            couple_factors[0] * g.face_inertia / c,
            couple_factors[1] * g.face_polar / c,
        ]);
    }
    let (trans, rot) = match rigid {
        Some(mode) => super::rigid::stiffness_rows(&super::rigid::contact_constants::<D>(
            &ij,
            &q0,
            &packing.volumes,
            &packing.materials,
            materials,
            mode,
        )),
        None => (Vec::new(), Vec::new()),
    };
    estimate_from_extra::<D>(
        &ij,
        &area,
        &q0,
        &normal,
        &compliance,
        &couple,
        &mass,
        &inertia,
        ExtraStiffness {
            translation: &trans,
            rotation: &rot,
        },
    )
}
