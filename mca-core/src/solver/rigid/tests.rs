//! Rigid bodies on hand-built square packings: platen compression, frictional sliding,
//! an elastic drop on a wall.

use super::contact_state::SLIDING;
use super::*;
use crate::material::IsotropicElastic;
use crate::math::D2;
use crate::packing::Packing;
use crate::response::ResponseFunction;
use crate::solver::{Damping, ForceBc, Profile, Solver, SolverConfig, VelocityBc};
use crate::switching::Never;

struct Elastic(IsotropicElastic);
impl<D: Dim> ResponseFunction<D> for Elastic {
    type State = ();
    fn materials(&self) -> usize {
        1
    }
    fn elastic(&self, _id: u16) -> &IsotropicElastic {
        &self.0
    }
}

const D: Real = 1e-3;

fn al() -> IsotropicElastic {
    IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap()
}

fn v2(x: Real, y: Real) -> <D2 as Dim>::Vector {
    D2::vector(&[x, y])
}

/// Component `k` of a 2D vector.
fn c(v: <D2 as Dim>::Vector, k: usize) -> Real {
    D2::component(&v, k)
}

fn still() -> Vec<Profile> {
    vec![Profile::Constant(0.0), Profile::Constant(0.0)]
}

fn solver(packing: &Packing<D2>, local_damping: Real) -> Solver<D2, Elastic, Never> {
    let probe = Solver::new(
        packing,
        Elastic(al()),
        Never,
        SolverConfig::new(StressMode::PlaneStress, 1e-9),
    )
    .unwrap();
    let mut cfg = SolverConfig::new(StressMode::PlaneStress, 0.5 * probe.stable_time_step());
    cfg.damping = Damping {
        local: local_damping,
        viscous: 0.0,
    };
    Solver::new(packing, Elastic(al()), Never, cfg).unwrap()
}

/// Platen compression of a square block of `nx` x `ny` automata between two
/// frictionless plane walls, the upper one moved down and held. Returns the apparent
/// modulus (wall force over the width against the wall displacement over the height),
/// the modulus of an interior gauge (rows 2 and `ny - 3`) and the relative difference of
/// the two wall forces.
fn platen(nx: usize, ny: usize) -> (Real, Real, Real) {
    let packing = crate::test_packings::square(nx, ny, D, 0.0);
    let mut s = solver(&packing, 0.3);
    let top = (ny - 1) as Real * D + 0.5 * D;
    let (v, tr, t1) = (0.01, 2e-5, 1e-5 * ny as Real);
    let none = Friction::new(0.0, 0.0).unwrap();
    s.add_rigid_body(RigidBody::new(
        "bottom",
        RigidShape::plane(v2(0.0, -0.5 * D), v2(0.0, 1.0)).unwrap(),
        still(),
        none,
    ))
    .unwrap();
    s.add_rigid_body(RigidBody::new(
        "top",
        RigidShape::plane(v2(0.0, top), v2(0.0, -1.0)).unwrap(),
        vec![
            Profile::Constant(0.0),
            Profile::Table(vec![[0.0, 0.0], [tr, -v], [t1, -v], [t1 + tr, 0.0]]),
        ],
        none,
    ))
    .unwrap();
    let row = |y: usize| -> Vec<u32> { (0..nx as u32).map(|x| (y * nx) as u32 + x).collect() };
    let (lo, hi) = (row(2), row(ny - 3));
    let gauge0 = c(s.group_centroid(&hi) - s.group_centroid(&lo), 1);
    let steps = ((t1 + tr + 3e-5 * ny as Real) / s.config.dt) as u64;
    s.run(steps).unwrap();
    let (b, t) = (&s.rigid.bodies[0], &s.rigid.bodies[1]);
    let stress = c(t.reaction, 1) / (nx as Real * D);
    let strain = -c(t.displacement, 1) / (ny as Real * D);
    let gauge = 1.0 - c(s.group_centroid(&hi) - s.group_centroid(&lo), 1) / gauge0;
    assert!(strain > 5e-5, "the wall moved {strain}");
    assert_eq!(b.contacts, nx as u32);
    let balance = (c(b.reaction, 1) + c(t.reaction, 1)) / c(t.reaction, 1);
    (stress / strain, stress / gauge, balance)
}

/// Platen compression (frictionless walls: uniaxial stress, plane stress): the interior
/// gauge gives Young's modulus to the accuracy of the elastic cases, and both walls
/// carry the same force. The apparent modulus from the wall travel is lower by a
/// boundary layer: the contact is an external force, so the surface automata's pivot
/// misses the wall's normal stress (as for a driven group); its error scales with the
/// surface-to-height ratio `1 / ny` (halves from 10 to 20 rows). On the square
/// lattice the contact spring itself is exactly the surface half cell (`k_n = 2 E h`).
#[test]
fn platen_compression_gives_young_modulus() {
    let e = al().young;
    let (app10, gauge10, bal10) = platen(6, 10);
    let (app20, gauge20, bal20) = platen(6, 20);
    let err = |x: Real| x / e - 1.0;
    eprintln!(
        "platen: 10 rows: apparent E error {:.2e}, gauge {:.2e}; 20 rows: apparent {:.2e}, \
         gauge {:.2e}; wall force balance {bal10:.1e}, {bal20:.1e}",
        err(app10),
        err(gauge10),
        err(app20),
        err(gauge20)
    );
    assert!(err(gauge10).abs() < 2e-3 && err(gauge20).abs() < 2e-3);
    assert!(bal10.abs() < 1e-3 && bal20.abs() < 1e-3);
    let ratio = err(app10) / err(app20);
    assert!(
        err(app10).abs() < 0.02,
        "apparent modulus error {}",
        err(app10)
    );
    assert!(
        (1.7..2.3).contains(&ratio),
        "boundary-layer error ratio {ratio}"
    );
}

/// A block pressed on a rigid plane by a constant normal force `N`, then dragged
/// sideways at its top: the wall's tangential reaction peaks at `mu_s N` when the block
/// starts to slide and settles at `mu_k N` while it slides (5 %).
#[test]
fn block_slides_on_a_wall_at_mu_times_the_normal_force() {
    let (nx, ny) = (4, 2);
    let packing = crate::test_packings::square(nx, ny, D, 0.0);
    let mut s = solver(&packing, 0.3);
    let (mu_s, mu_k) = (0.5, 0.4);
    s.add_rigid_body(RigidBody::new(
        "plate",
        RigidShape::plane(v2(0.0, -0.5 * D), v2(0.0, 1.0)).unwrap(),
        still(),
        Friction::new(mu_s, mu_k).unwrap(),
    ))
    .unwrap();
    let top: Vec<u32> = (0..nx as u32)
        .map(|x| (ny - 1) as u32 * nx as u32 + x)
        .collect();
    let n_force = 2e4;
    let (t1, t2, ramp, vx) = (5e-5, 1e-4, 1e-5, 0.02);
    s.add_force_bc(ForceBc {
        name: "press".into(),
        group: top.clone(),
        components: vec![None, Some(Profile::Table(vec![[0.0, 0.0], [t1, -n_force]]))],
    })
    .unwrap();
    s.add_velocity_bc(VelocityBc {
        name: "drag".into(),
        group: top,
        components: vec![
            Some(Profile::Table(vec![[0.0, 0.0], [t2, 0.0], [t2 + ramp, vx]])),
            None,
        ],
        fix_rotation: true,
    })
    .unwrap();
    let steps = ((t2 + 4e-4) / s.config.dt) as u64;
    let (mut peak, mut late, mut count): (Real, Real, u32) = (0.0, 0.0, 0);
    // Late steps with a contact slipping at the kinetic limit.
    let mut slipping_steps = 0;
    for k in 0..steps {
        s.advance().unwrap();
        let r = s.rigid.bodies[0].reaction;
        let ratio = c(r, 0).abs() / c(r, 1).abs();
        if s.time > t2 {
            peak = peak.max(ratio);
        }
        if k > 3 * steps / 4 {
            late += ratio;
            count += 1;
            let h = &s.rigid.bodies[0].history;
            slipping_steps += h.state.contains(&SLIDING) as u32;
        }
    }
    let sliding = late / count as Real;
    let r = s.rigid.bodies[0].reaction;
    let bottom: Vec<u32> = (0..nx as u32).collect();
    let travel = c(s.group_displacement(&bottom), 0);
    let drive = vx * (s.time - t2 - 0.5 * ramp);
    eprintln!(
        "block on a rigid plate: normal {:.4e} N, peak {peak:.4} (mu_s {mu_s}), sliding {sliding:.4} (mu_k {mu_k}), slipping in {slipping_steps} of the last {count} steps",
        c(r, 1)
    );
    assert!(
        (c(r, 1).abs() / n_force - 1.0).abs() < 0.02,
        "normal force {}",
        c(r, 1)
    );
    assert!(
        2 * slipping_steps > count && travel > 0.9 * drive,
        "slid {travel} m of {drive} m, slipping in {slipping_steps} of {count} steps"
    );
    assert!((peak - mu_s).abs() <= 0.05 * mu_s, "peak ratio {peak}");
    assert!(
        (sliding - mu_k).abs() <= 0.05 * mu_k,
        "sliding ratio {sliding}"
    );
    assert!(s.energy.friction > 0.0);
}

/// An elastic block thrown onto a frictionless wall (no damping): the momentum it
/// gains equals the wall's impulse, the energy does not grow and the block rebounds.
#[test]
fn dropped_block_rebounds_with_the_wall_impulse() {
    let packing = crate::test_packings::square(3, 3, D, 0.0);
    let mut s = solver(&packing, 0.0);
    s.add_rigid_body(RigidBody::new(
        "floor",
        RigidShape::plane(v2(0.0, -0.52 * D), v2(0.0, 1.0)).unwrap(),
        still(),
        Friction::new(0.0, 0.0).unwrap(),
    ))
    .unwrap();
    let v0 = 10.0;
    for v in s.automata.vel.iter_mut() {
        *v = v2(0.0, -v0);
    }
    let p0 = s.momentum();
    let k0 = s.kinetic_energy();
    let b0 = s.energy_balance();
    let mut impulse = v2(0.0, 0.0);
    let (mut touched, mut max_growth): (bool, Real) = (false, 0.0);
    let steps = (2e-5 / s.config.dt) as u64;
    for _ in 0..steps {
        s.advance().unwrap();
        let body = &s.rigid.bodies[0];
        impulse -= body.reaction * s.config.dt;
        touched |= body.contacts > 0;
        let e = s.kinetic_energy() + s.energy.pair_work;
        max_growth = max_growth.max(e / k0 - 1.0);
    }
    let body = &s.rigid.bodies[0];
    assert!(
        touched && body.contacts == 0,
        "the block hit and left the wall"
    );
    let dp = s.momentum() - p0;
    let p_err = (dp - impulse).norm() / dp.norm();
    let drift = (s.energy_balance() - b0) / k0;
    let rebound = c(s.momentum(), 1) / c(p0, 1).abs();
    eprintln!(
        "drop: impulse {:.6e} vs momentum change {:.6e} (rel. error {p_err:.1e}), rebound \
         {rebound:.3} of the impact momentum, energy growth {max_growth:.1e}, balance drift {drift:.1e}",
        c(impulse, 1),
        c(dp, 1)
    );
    assert!(
        p_err < 1e-9,
        "impulse and momentum change differ by {p_err}"
    );
    assert!(rebound > 0.5, "rebound {rebound}");
    assert!(max_growth < 1e-2, "energy grew by {max_growth}");
    assert!(drift.abs() < 1e-2, "energy balance drifted by {drift}");
    assert!(c(dp, 0).abs() < 1e-12 * dp.norm());
}

/// The stable step estimate falls when a wall is stiffer than the pairs: here the wall
/// stiffness is `E' S / R`, above the pair stiffness `S / C = G S / R` of the square
/// lattice, and an automaton of a single-column specimen has few pairs.
#[test]
fn step_estimate_counts_the_wall() {
    let packing = crate::test_packings::square(1, 2, D, 0.0);
    let mut s = solver(&packing, 0.0);
    let before = s.stable_time_step();
    s.add_rigid_body(RigidBody::new(
        "floor",
        RigidShape::plane(v2(0.0, -0.5 * D), v2(0.0, 1.0)).unwrap(),
        still(),
        Friction::default(),
    ))
    .unwrap();
    let after = s.stable_time_step();
    assert!(
        after < before,
        "estimate {after} with the wall, {before} without"
    );
    let est = super::super::estimate_stable_step_rigid(
        &packing,
        &[al()],
        s.config.couple_factors,
        StressMode::PlaneStress,
    );
    assert_eq!(est.dt, after);
}
