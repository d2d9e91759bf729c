//! The explicit many-body MCA solver (formulation 2-7, 10).
//!
//! [`Solver`] is generic over the dimension `D`, the response function `R` and the
//! switching criterion `S`, so an elastic scene (`R::HAS_CORRECTION == false`,
//! `S = Never`) compiles no plasticity and no switching code.
//!
//! One step (formulation 10.1): half kick, drift, pair kinematics with frame rotation,
//! elastic predictor with the implicit pivot, radial return with the pair-consistent
//! corrector, switching, gather of forces, torques and average stresses, damping and
//! boundary conditions, half kick. Scenes that can make new contacts first update the
//! contact list ([`NewContacts`]).

mod avx2_kernel;
mod boundary;
mod checkpoint;
mod config;
mod contact;
mod contact_search;
mod gather;
mod integrate;
mod kinematics;
mod kinematics_lanes;
mod kinematics_lanes_2d;
#[cfg(target_arch = "x86_64")]
mod lanes;
mod mean_stress;
mod memory;
mod pair_class;
mod pair_num;
mod par;
mod pivot_history;
mod plastic;
mod plastic_split;
mod plastic_split_lanes;
mod plastic_zone;
mod prefetch;
pub mod rigid;
mod scatter;
mod stability;
mod state;
mod stress_field;
mod switch;
mod timers;
mod update;
mod update_lanes;
mod watch;

pub use boundary::{ForceBc, Profile, VelocityBc};
pub use checkpoint::{Column, ColumnData, Snapshot, SNAPSHOT_VERSION};
pub use config::{Damping, MeanStressScheme, PivotStart, PlasticIteration, SolverConfig};
pub use contact::Friction;
pub use contact_search::NewContacts;
pub use pair_class::{PairClasses, PairConstants};
pub use rigid::{RigidBodies, RigidBody, RigidShape};
pub use stability::{
    critical_time_step, estimate_from, estimate_from_extra, estimate_stable_step,
    estimate_stable_step_rigid, CriticalStep, ExtraStiffness, StepEstimate, MAX_DOFS,
};
pub use state::{pair_state, Automata, Incidence, Pairs};
pub use timers::Timers;
pub use watch::{WatchLimits, WatchReference};

use crate::error::{Error, Result};
use crate::material::{SplitConstants, StressMode};
use crate::math::{Dim, Real, VectorSpace};
use crate::packing::Packing;
use crate::response::ResponseFunction;
use crate::switching::{Never, SwitchingCriterion};

/// Energy accounts, J (formulation 11, items 3-4).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// Work stored in the pairs (elastic energy plus what plasticity dissipated), J.
    pub pair_work: Real,
    /// Energy removed by damping, J.
    pub damping: Real,
    /// Work done on the specimen by prescribed velocities and forces, J.
    pub external: Real,
    /// Energy released by pair switching, J.
    pub fracture: Real,
    /// Energy dissipated by friction, J.
    pub friction: Real,
}

/// The explicit MCA solver.
pub struct Solver<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D> = Never> {
    /// Settings.
    pub config: SolverConfig,
    /// Constitutive law.
    pub response: R,
    /// Switching criterion.
    pub criterion: S,
    /// Automata.
    pub automata: Automata<D, R::State>,
    /// Pairs. A step of a scene without switching reuses the pivot coefficients of the
    /// pairs from its first step: after changing pairs, their constants or the
    /// automaton volumes by hand, call [`Solver::pairs_changed`].
    pub pairs: Pairs<D>,
    /// Pairs of each automaton.
    pub incidence: Incidence,
    /// Prescribed velocities.
    pub velocity_bcs: Vec<VelocityBc>,
    /// Prescribed forces.
    pub force_bcs: Vec<ForceBc>,
    /// Simulated time, s.
    pub time: Real,
    /// Steps taken.
    pub step: u64,
    /// Energy accounts.
    pub energy: Energy,
    /// Time per phase.
    pub timers: Timers,
    /// Pivot sweeps of the last step.
    pub last_sweeps: u32,
    /// Plastic corrector passes of the last step (0 when no automaton yielded).
    pub last_plastic_passes: u32,
    /// Reaction force of each velocity condition's group (the force the surroundings
    /// apply to hold the prescribed components), N, updated every step.
    pub reactions: Vec<D::Vector>,
    /// Rigid bodies in contact with the automata (none by default).
    pub rigid: RigidBodies<D>,
    consts: Vec<SplitConstants>,
    pivot_work: mean_stress::PivotWork,
    plastic_work: plastic::PlasticWork<R::State>,
    // Whether `automata.stress`, `skew` and `pivot` belong to the last step (see
    // `stress_field`).
    stress_current: bool,
    // Per-chunk partial sums of the parallel passes (scratch, kept between steps).
    chunk_sums: Vec<Real>,
    // Inverse automaton volumes of the stress scatter, 1/m^3 (scratch, kept between
    // steps; empty until a stress scatter).
    inv_volume: Vec<Real>,
    // The pairs each task of the scatter walks (rebuilt when the incidence or the
    // thread count changes).
    scatter_plan: scatter::ScatterPlan,
    // Per-chunk damping and external work of the second half kick (scratch).
    chunk_pairs: Vec<[Real; 2]>,
    // Velocity-condition masks: per automaton and component, the condition index + 1.
    prescribed: Vec<[u16; 3]>,
    rotation_fixed: Vec<bool>,
    // Prescribed force on each automaton (empty without force conditions).
    external_force: Vec<D::Vector>,
    /// Energy reference of the blow-up watch (set at the first step).
    pub watch_reference: Option<WatchReference>,
    // Pairs switching this step (scratch of the switching pass).
    switch_list: Vec<u32>,
    /// Per-pair switch decisions of the step (scratch of [`Solver::switch_pairs`]).
    switch_flags: Vec<bool>,
    // Search for new contacts (formulation 9.2).
    contacts: contact_search::ContactSearch<D>,
    // Whether the pair passes update four pairs at a time where the processor can (the
    // kinematics and the normal update, in 2D and 3D; the same results; off only to
    // test that).
    lane_passes: bool,
    // Whether the four-pair passes may run their AVX-512VL build (`avx2_kernel`).
    wide_lanes: bool,
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// Sets up a solver on a packing. Masses and inertias follow from the material
    /// densities (formulation 1.4); pair compliances from the elastic constants (3.4).
    pub fn new(
        packing: &Packing<D>,
        response: R,
        criterion: S,
        config: SolverConfig,
    ) -> Result<Self> {
        if (D::N == 3) != (config.mode == StressMode::ThreeD) {
            return Err(Error::Invalid {
                what: "mode".into(),
                why: format!(
                    "stress mode {} does not fit a {} scene",
                    config.mode.name(),
                    D::NAME
                ),
            });
        }
        if R::HAS_CORRECTION && !R::PLANE_STRESS && config.mode == StressMode::PlaneStress {
            return Err(Error::Invalid {
                what: "mode".into(),
                why: "this material model has no plane-stress return (formulation 6.5: \
                      `ResponseFunction::plane_stress_return`); use plane strain or 3D"
                    .into(),
            });
        }
        if !(config.dt.is_finite() && config.dt > 0.0) {
            return Err(Error::Invalid {
                what: "time_step".into(),
                why: format!("dt = {} s; it must be > 0", config.dt),
            });
        }
        if packing.is_empty() {
            return Err(Error::Invalid {
                what: "specimen".into(),
                why: "the specimen holds no automaton".into(),
            });
        }
        let nmat = response.materials();
        let mut consts = Vec::with_capacity(nmat);
        for m in 0..nmat {
            let e = response.elastic(m as u16);
            e.validate().map_err(|err| Error::Invalid {
                what: format!("materials[{m}]"),
                why: err.to_string(),
            })?;
            consts.push(e.split(config.mode));
        }
        if let Some(&bad) = packing.materials.iter().find(|&&m| m as usize >= nmat) {
            return Err(Error::Invalid {
                what: "material id".into(),
                why: format!("an automaton uses material {bad}, but only {nmat} are defined"),
            });
        }
        contact_search::validate(&config.new_contacts, S::ACTIVE)?;
        let density: Vec<Real> = consts.iter().map(|c| c.density).collect();
        let mass = packing.masses(&density);
        let inertia = packing.inertias(&mass);
        let mut automata = Automata::from_packing(packing, mass, inertia);
        automata.fit_optional(config.mode.has_virtual_zz(), R::HAS_CORRECTION, S::ACTIVE);
        if Self::STRESS_ON_DEMAND {
            automata.drop_stresses();
        }
        let mut pairs = Pairs::from_packing(packing, |g| {
            let ci = &consts[automata.material[g.i as usize] as usize];
            let cj = &consts[automata.material[g.j as usize] as usize];
            let [qi, qj] = g.q0;
            let si = qi / ci.two_g;
            let sj = qj / cj.two_g;
            let c = si + sj;
            PairConstants {
                area: g.area,
                q0: g.q0,
                compliance: c,
                weight: si / c,
                couple_stiffness: [
                    config.couple_factors[0] * g.face_inertia / c,
                    config.couple_factors[1] * g.face_polar / c,
                ],
            }
        });
        Self::fit_increments(&mut pairs);
        pairs.fit_unlinked(S::ACTIVE);
        let incidence = Incidence::new(automata.len(), &pairs.ij);
        let n = automata.len();
        let plastic_work =
            plastic::PlasticWork::new(R::HAS_CORRECTION, config.mode.has_virtual_zz(), n);
        Ok(Solver {
            config,
            response,
            criterion,
            automata,
            pairs,
            incidence,
            velocity_bcs: Vec::new(),
            force_bcs: Vec::new(),
            time: 0.0,
            step: 0,
            energy: Energy::default(),
            timers: Timers::default(),
            last_sweeps: 0,
            last_plastic_passes: 0,
            reactions: Vec::new(),
            rigid: RigidBodies::default(),
            consts,
            pivot_work: mean_stress::PivotWork::new(n),
            plastic_work,
            stress_current: !Self::STRESS_ON_DEMAND,
            chunk_sums: Vec::new(),
            inv_volume: Vec::new(),
            scatter_plan: Default::default(),
            chunk_pairs: Vec::new(),
            prescribed: vec![[0; 3]; n],
            rotation_fixed: vec![false; n],
            external_force: Vec::new(),
            watch_reference: None,
            switch_list: Vec::new(),
            switch_flags: Vec::new(),
            contacts: contact_search::ContactSearch::new(
                packing,
                config.new_contacts.skin,
                S::ACTIVE && config.new_contacts.enabled,
            ),
            lane_passes: true,
            wide_lanes: true,
        })
    }

    /// Drops the coefficients cached from the pairs (the next step rebuilds them).
    pub fn pairs_changed(&mut self) {
        self.pivot_work.fresh = false;
    }

    /// Elastic split constants of each material in the scene's mode.
    pub fn split_constants(&self) -> &[SplitConstants] {
        &self.consts
    }

    /// Adds a prescribed-velocity condition. Automata of later conditions override
    /// earlier ones component by component.
    pub fn add_velocity_bc(&mut self, bc: VelocityBc) -> Result<()> {
        self.check_group(&bc.name, &bc.group)?;
        if bc.components.len() != D::N {
            return Err(Error::Invalid {
                what: format!("boundary `{}`", bc.name),
                why: format!(
                    "{} velocity components given, {} expected",
                    bc.components.len(),
                    D::N
                ),
            });
        }
        for p in bc.components.iter().flatten() {
            p.validate().map_err(|why| Error::Invalid {
                what: format!("boundary `{}` velocity", bc.name),
                why,
            })?;
        }
        let idx = self.velocity_bcs.len() as u16 + 1;
        for &a in &bc.group {
            for (k, c) in bc.components.iter().enumerate() {
                if c.is_some() {
                    self.prescribed[a as usize][k] = idx;
                }
            }
            if bc.fix_rotation {
                self.rotation_fixed[a as usize] = true;
            }
        }
        self.velocity_bcs.push(bc);
        self.reactions.push(D::Vector::zero());
        Ok(())
    }

    /// Adds a prescribed-force condition.
    pub fn add_force_bc(&mut self, bc: ForceBc) -> Result<()> {
        self.check_group(&bc.name, &bc.group)?;
        if bc.components.len() != D::N {
            return Err(Error::Invalid {
                what: format!("load `{}`", bc.name),
                why: format!(
                    "{} force components given, {} expected",
                    bc.components.len(),
                    D::N
                ),
            });
        }
        for p in bc.components.iter().flatten() {
            p.validate().map_err(|why| Error::Invalid {
                what: format!("load `{}` force", bc.name),
                why,
            })?;
        }
        self.force_bcs.push(bc);
        Ok(())
    }

    fn check_group(&self, name: &str, group: &[u32]) -> Result<()> {
        if group.is_empty() {
            return Err(Error::Invalid {
                what: format!("group `{name}`"),
                why: "the group selects no automaton".into(),
            });
        }
        if let Some(a) = group.iter().find(|&&a| a as usize >= self.automata.owned) {
            return Err(Error::Invalid {
                what: format!("group `{name}`"),
                why: format!("automaton {a} does not exist"),
            });
        }
        Ok(())
    }

    /// Advances `n` steps.
    pub fn run(&mut self, n: u64) -> Result<()> {
        for _ in 0..n {
            self.advance()?;
        }
        Ok(())
    }

    /// One velocity-Verlet step (formulation 10.1).
    pub fn advance(&mut self) -> Result<()> {
        if self.config.check_every > 0 {
            self.watch_start();
        }
        let mut t = std::time::Instant::now();
        if S::ACTIVE && self.config.new_contacts.enabled {
            self.update_contacts();
            timers::lap(&mut t, &mut self.timers.contacts);
        }
        self.half_kick_and_drift();
        timers::lap(&mut t, &mut self.timers.integrate);
        self.pair_kinematics();
        timers::lap(&mut t, &mut self.timers.kinematics);
        let sweeps = self.solve_pivot();
        self.last_sweeps = sweeps;
        self.timers.sweeps += sweeps as u64;
        timers::lap(&mut t, &mut self.timers.mean_stress);
        self.update_pairs();
        timers::lap(&mut t, &mut self.timers.pair_update);
        let mut stress_final = false;
        let mut forces_final = false;
        if R::HAS_CORRECTION {
            // Without switching the trial forces are final wherever the return
            // re-splits no pair, so they are scattered with the trial stresses and only
            // the automata with a re-split pair gather theirs again.
            if S::ACTIVE {
                self.scatter_stress();
            } else {
                self.scatter_all();
            }
            // The trial stresses, or the final ones of the consistent return.
            let passes = self.plastic_correction()?;
            if !S::ACTIVE {
                if passes > 0 {
                    self.gather_forces_of_resplit();
                }
                forces_final = true;
            }
            self.last_plastic_passes = passes;
            self.timers.plastic_passes += passes as u64;
            self.timers.plastic_steps += (passes > 0) as u64;
            self.timers.max_plastic_passes = self.timers.max_plastic_passes.max(passes);
            stress_final = true;
            timers::lap(&mut t, &mut self.timers.plastic);
        }
        if S::ACTIVE {
            self.contact_law();
            self.switch_pairs();
            timers::lap(&mut t, &mut self.timers.switching);
            // Contacts and switches changed pair forces after the stress gather.
            stress_final = false;
        }
        if !forces_final {
            if stress_final || Self::STRESS_ON_DEMAND {
                self.scatter_forces();
            } else {
                self.scatter_all();
            }
        }
        self.stress_current = !Self::STRESS_ON_DEMAND;
        // Skews set from an outside solution belong to the state before this step.
        if !self.automata.skew.is_empty() {
            self.automata.skew = Vec::new();
        }
        if !self.rigid.is_empty() {
            self.rigid_contacts();
        }
        timers::lap(&mut t, &mut self.timers.gather);
        self.time += self.config.dt;
        self.step += 1;
        self.finish_step();
        timers::lap(&mut t, &mut self.timers.integrate);
        self.timers.steps += 1;
        if self.config.check_every > 0 && self.step % self.config.check_every == 0 {
            self.check_watch()?;
        }
        Ok(())
    }

    /// Stable time step estimate of the stiffest automaton, s: see [`estimate_from`]
    /// (translation, co-rotation and couples; 0.72-0.80 of the exact critical step of
    /// every lattice, any Poisson ratio). Uses the reference normals. With rigid bodies,
    /// every automaton counts as touching one (stiffness [`rigid::stiffness_rows`]).
    pub fn stable_time_step(&self) -> Real {
        self.step_estimate().dt
    }

    /// [`Solver::stable_time_step`] with the automaton that sets it.
    pub fn step_estimate(&self) -> StepEstimate {
        let a = &self.automata;
        let p = &self.pairs;
        let normal: Vec<D::Vector> =
            p.ij.iter()
                .map(|&[i, j]| {
                    let d = a.ref_pos[j as usize] - a.ref_pos[i as usize];
                    d * (1.0 / d.norm())
                })
                .collect();
        let (trans, rot) = self.rigid_stiffness();
        estimate_from_extra::<D>(
            &p.ij,
            &p.per_pair(|c| c.area),
            &p.per_pair(|c| c.q0),
            &normal,
            &p.per_pair(|c| c.compliance),
            &p.per_pair(|c| c.couple_stiffness),
            &a.mass[..a.owned],
            &a.inertia[..a.owned],
            ExtraStiffness {
                translation: &trans,
                rotation: &rot,
            },
        )
    }

    /// Kinetic energy (translation and rotation), J.
    pub fn kinetic_energy(&self) -> Real {
        let a = &self.automata;
        (0..a.owned)
            .map(|i| {
                0.5 * (a.mass[i] * a.vel[i].norm_squared()
                    + a.inertia[i] * a.angvel[i].norm_squared())
            })
            .sum()
    }

    /// Total linear momentum, kg m/s.
    pub fn momentum(&self) -> D::Vector {
        let a = &self.automata;
        let mut p = D::Vector::zero();
        for i in 0..a.owned {
            p += a.vel[i] * a.mass[i];
        }
        p
    }

    /// Total angular momentum about the origin, including spins, kg m^2/s.
    pub fn angular_momentum(&self) -> D::AngVector {
        let a = &self.automata;
        let mut l = D::AngVector::zero();
        for i in 0..a.owned {
            l += D::cross(&a.pos[i], &(a.vel[i] * a.mass[i])) + a.angvel[i] * a.inertia[i];
        }
        l
    }

    /// Mean displacement of a group from its reference positions, m.
    pub fn group_displacement(&self, group: &[u32]) -> D::Vector {
        let a = &self.automata;
        let mut u = D::Vector::zero();
        for &g in group {
            u += a.pos[g as usize] - a.ref_pos[g as usize];
        }
        u * (1.0 / group.len().max(1) as Real)
    }

    /// Mean position of a group, m.
    pub fn group_centroid(&self, group: &[u32]) -> D::Vector {
        let a = &self.automata;
        let mut u = D::Vector::zero();
        for &g in group {
            u += a.pos[g as usize];
        }
        u * (1.0 / group.len().max(1) as Real)
    }

    /// Sum of the internal (pair) forces on a group, N.
    pub fn group_force(&self, group: &[u32]) -> D::Vector {
        let mut f = D::Vector::zero();
        for &g in group {
            f += self.automata.force[g as usize];
        }
        f
    }

    /// Volume-weighted mean of the average stress over a group, Pa.
    pub fn group_stress(&self, group: &[u32]) -> D::Sym {
        let a = &self.automata;
        let mut s = D::Sym::default();
        let mut v = 0.0;
        for &g in group {
            s += self.stress_of(g as usize) * a.volume[g as usize];
            v += a.volume[g as usize];
        }
        s * (1.0 / v)
    }

    /// Total energy balance `kinetic + pair work + dissipation - external work`, J;
    /// constant for a correct run (formulation 11.4). Dissipation is damping,
    /// fracture and friction.
    pub fn energy_balance(&self) -> Real {
        let e = &self.energy;
        self.kinetic_energy() + e.pair_work + e.damping + e.fracture + e.friction - e.external
    }

    /// [`Solver::energy_balance`] less velocity Verlet's telescoping term
    /// `sum_i (dt/2)^2 (|F_i|^2 / 2 m_i + |T_i|^2 / 2 J_i)`, J. Verlet's kinetic energy
    /// change over a step is the mid-point work of the applied forces plus the change
    /// of that term, so the balance oscillates with it (most visibly while contacts
    /// carry large forces); this one does not. Constant while the forces are smooth in
    /// the positions; a contact closing within a step lowers it.
    pub fn shadow_energy(&self) -> Real {
        let a = &self.automata;
        let h = 0.5 * self.config.dt;
        let term: Real = (0..a.owned)
            .map(|i| {
                0.5 * h
                    * h
                    * (a.force[i].norm_squared() / a.mass[i]
                        + a.torque[i].norm_squared() / a.inertia[i])
            })
            .sum();
        self.energy_balance() - term
    }
}

#[cfg(test)]
mod contact_search_tests;
#[cfg(test)]
mod switch_tests;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_threads;
