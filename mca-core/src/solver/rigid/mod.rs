//! Rigid bodies (walls, platens, indenters) in frictional contact with the automata.
//!
//! A body is a [`RigidShape`] moved by a prescribed velocity (a [`Profile`] per
//! component: constant, ramp or table). It acts on each automaton as on a sphere
//! (disc in 2D) of the automaton's *contact radius* `R_i`: the smallest reference lever
//! arm `q0` of its pairs, `r0 / 2` on the regular lattices.
//!
//! **Normal law** (compression only): the automaton's side of a pair whose partner is
//! rigid. A pair side of length `q0 = R_i` and face area `S_i` compressed by `delta`
//! carries `sigma = E' delta / R_i` in uniaxial stress normal to the face, with `E'`
//! the uniaxial-stress modulus of the stress mode (`E` in 3D and plane stress,
//! `E / (1 - nu^2)` in plane strain; this is `2G eps + c p` of formulation 3.1 with the
//! pivot of uniaxial stress). So `F_n = k_n delta`, `k_n = E' S_i / R_i`. The face
//! area is that of a prism of the cell's volume and height `2 R_i`, `S_i = Omega_i / (2
//! R_i)`: `a^2` for SC, `0.866 r0 h` for the hexagonal lattice, `0.707 r0^2` for FCC.
//! The contact does not enter the automaton's pivot or average stress (it is an
//! external force, like a prescribed load).
//!
//! **Tangential law**: an elastic spring on the sliding of the contact point,
//! `k_t = 2G S_i / R_i` (the shear law 3.5 of a side), capped by Coulomb friction with
//! static and kinetic coefficients (the same rule as unlinked pairs,
//! [`super::Friction`]). The spring force is kept per automaton and body, carried
//! with the contact normal from step to step (tilt, formulation 7.3). The contact point
//! is on the body's surface, `dist` from the centre along `-n`, so friction exerts a
//! torque on the automaton.
//!
//! **Energy**: the mid-point work of the contact forces over the contact point's
//! motion relative to the body goes into the pair work (the contact spring is a half
//! pair) less what friction dissipated (into the friction account); the work of the
//! body's own motion, `F . v_body dt`, into the external work.
//!
//! **Reaction**: each body records the force the specimen exerts on it, N (minus the
//! sum of its contact forces on the automata).

mod contact;
mod shape;

pub use shape::RigidShape;

use super::boundary::Profile;
use super::contact::Friction;
use crate::error::{Error, Result};
use crate::material::{IsotropicElastic, StressMode};
use crate::math::{Dim, Real, VectorSpace};

/// Contact states of an automaton with a body.
pub mod contact_state {
    /// Not touching.
    pub const OPEN: u8 = 0;
    /// Touching, tangential spring below the friction limit.
    pub const STICKING: u8 = 1;
    /// Touching and slipping at the kinetic limit.
    pub const SLIDING: u8 = 2;
}

/// Contact history of one body with every automaton (struct of arrays, one entry per
/// automaton).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactHistory<D: Dim> {
    /// [`contact_state`].
    pub state: Vec<u8>,
    /// Contact normal of the last step (from the body towards the automaton).
    pub normal: Vec<D::Vector>,
    /// Tangential spring force on the automaton, N.
    pub tangent: Vec<D::Vector>,
    /// Total contact force on the automaton of the last step, N.
    pub force: Vec<D::Vector>,
}

impl<D: Dim> ContactHistory<D> {
    fn new(n: usize) -> Self {
        ContactHistory {
            state: vec![contact_state::OPEN; n],
            normal: vec![D::Vector::zero(); n],
            tangent: vec![D::Vector::zero(); n],
            force: vec![D::Vector::zero(); n],
        }
    }
}

/// A rigid body with a prescribed translation.
#[derive(Clone, Debug)]
pub struct RigidBody<D: Dim> {
    /// Name (for outputs).
    pub name: String,
    /// Surface in the initial position.
    pub shape: RigidShape<D>,
    /// Velocity, one profile per component, m/s.
    pub velocity: Vec<Profile>,
    /// Coulomb friction with the automata.
    pub friction: Friction,
    /// Displacement from the initial position, m.
    pub displacement: D::Vector,
    /// Force of the specimen on the body in the last step, N.
    pub reaction: D::Vector,
    /// Work the body has done on the specimen, J.
    pub work: Real,
    /// Automata touching the body in the last step.
    pub contacts: u32,
    /// Per-automaton contact history.
    pub history: ContactHistory<D>,
}

impl<D: Dim> RigidBody<D> {
    /// A body at rest in its initial position.
    pub fn new(
        name: impl Into<String>,
        shape: RigidShape<D>,
        velocity: Vec<Profile>,
        friction: Friction,
    ) -> Self {
        RigidBody {
            name: name.into(),
            shape,
            velocity,
            friction,
            displacement: D::Vector::zero(),
            reaction: D::Vector::zero(),
            work: 0.0,
            contacts: 0,
            history: ContactHistory::default(),
        }
    }

    /// Velocity at time `t`, m/s.
    #[inline]
    pub fn velocity_at(&self, t: Real) -> D::Vector {
        let mut v = D::Vector::zero();
        for (k, p) in self.velocity.iter().enumerate() {
            v.set(k, p.at(t));
        }
        v
    }

    fn validate(&self) -> Result<()> {
        let what = format!("rigid body `{}`", self.name);
        if self.velocity.len() != D::N {
            return Err(Error::Invalid {
                what,
                why: format!(
                    "{} velocity components given, {} expected",
                    self.velocity.len(),
                    D::N
                ),
            });
        }
        for p in &self.velocity {
            p.validate().map_err(|why| Error::Invalid {
                what: what.clone(),
                why,
            })?;
        }
        self.friction.validate().map_err(|e| Error::Invalid {
            what,
            why: e.to_string(),
        })
    }
}

/// Per-automaton contact constants against rigid bodies.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ContactConstants {
    /// Contact radius `R_i`, m.
    pub radius: Vec<Real>,
    /// Normal stiffness `k_n = E' S_i / R_i`, N/m.
    pub normal: Vec<Real>,
    /// Tangential stiffness `k_t = 2G S_i / R_i`, N/m.
    pub tangential: Vec<Real>,
}

/// Uniaxial-stress modulus of a stress mode, Pa: `E`, or `E / (1 - nu^2)` in plane
/// strain.
pub fn uniaxial_modulus(e: &IsotropicElastic, mode: StressMode) -> Real {
    match mode {
        StressMode::PlaneStrain => e.young / (1.0 - e.poisson * e.poisson),
        StressMode::ThreeD | StressMode::PlaneStress => e.young,
    }
}

/// The [`ContactConstants`] of automata with cell volumes `volume` (m^3) and materials
/// `material` (indices into `elastic`), joined by the pairs `ij` with lever arms `q0`.
/// An automaton without pairs takes the smallest radius of the others (or, in a
/// packing without pairs, that of the ball, or the disc of unit thickness, of its
/// volume).
pub fn contact_constants<D: Dim>(
    ij: &[[u32; 2]],
    q0: &[[Real; 2]],
    volume: &[Real],
    material: &[u16],
    elastic: &[IsotropicElastic],
    mode: StressMode,
) -> ContactConstants {
    let n = volume.len();
    let mut radius = vec![Real::INFINITY; n];
    for (p, q) in ij.iter().zip(q0) {
        for s in 0..2 {
            let a = p[s] as usize;
            radius[a] = radius[a].min(q[s]);
        }
    }
    let smallest = radius.iter().copied().fold(Real::INFINITY, Real::min);
    let mut c = ContactConstants {
        radius,
        normal: vec![0.0; n],
        tangential: vec![0.0; n],
    };
    for a in 0..n {
        let v = volume[a];
        if !c.radius[a].is_finite() {
            c.radius[a] = if smallest.is_finite() {
                smallest
            } else if D::N == 3 {
                (3.0 * v / (4.0 * core::f64::consts::PI)).cbrt()
            } else {
                (v / core::f64::consts::PI).sqrt()
            };
        }
        let r = c.radius[a];
        let area = v / (2.0 * r);
        let e = &elastic[material[a] as usize];
        c.normal[a] = uniaxial_modulus(e, mode) * area / r;
        c.tangential[a] = 2.0 * e.shear() * area / r;
    }
    c
}

/// The rigid bodies of a solver and the automata's contact constants.
#[derive(Clone, Debug, Default)]
pub struct RigidBodies<D: Dim> {
    /// The bodies, in the order added.
    pub bodies: Vec<RigidBody<D>>,
    /// Contact constants of every automaton (set when the first body is added).
    pub constants: ContactConstants,
}

impl<D: Dim> RigidBodies<D> {
    /// True when the scene has no rigid body (the contact pass is skipped).
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }
}

impl<
        D: Dim,
        R: crate::response::ResponseFunction<D>,
        S: crate::switching::SwitchingCriterion<D>,
    > super::Solver<D, R, S>
{
    /// Adds a rigid body. Its contact history starts open for every automaton.
    pub fn add_rigid_body(&mut self, mut body: RigidBody<D>) -> Result<()> {
        body.validate()?;
        if self.rigid.bodies.iter().any(|b| b.name == body.name) {
            return Err(Error::Invalid {
                what: format!("rigid body `{}`", body.name),
                why: "another body has the same name".into(),
            });
        }
        if self.rigid.is_empty() {
            let elastic: Vec<IsotropicElastic> = (0..self.response.materials())
                .map(|m| *self.response.elastic(m as u16))
                .collect();
            let a = &self.automata;
            self.rigid.constants = contact_constants::<D>(
                &self.pairs.ij,
                &self.pairs.per_pair(|c| c.q0),
                &a.volume,
                &a.material,
                &elastic,
                self.config.mode,
            );
        }
        body.history = ContactHistory::new(self.automata.len());
        self.rigid.bodies.push(body);
        Ok(())
    }

    /// Per-automaton stiffness that contacts with rigid bodies can add, for the stable
    /// step estimate: translation `max(k_n, k_t)` (N/m) and rotation `k_t R^2`
    /// (N m/rad). Empty without bodies.
    pub(super) fn rigid_stiffness(&self) -> (Vec<Real>, Vec<Real>) {
        if self.rigid.is_empty() {
            return (Vec::new(), Vec::new());
        }
        stiffness_rows(&self.rigid.constants)
    }
}

/// Translational and rotational stiffness rows of [`ContactConstants`] for the stable
/// step estimate (see [`super::estimate_from_extra`]).
pub fn stiffness_rows(c: &ContactConstants) -> (Vec<Real>, Vec<Real>) {
    let trans = c
        .normal
        .iter()
        .zip(&c.tangential)
        .map(|(kn, kt)| kn.max(*kt))
        .collect();
    let rot = c
        .tangential
        .iter()
        .zip(&c.radius)
        .map(|(kt, r)| kt * r * r)
        .collect();
    (trans, rot)
}

#[cfg(test)]
mod tests;
