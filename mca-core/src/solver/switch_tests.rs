//! Tests of the switching pass and the unlinked contact law on hand-built packings.

use super::*;
use crate::material::IsotropicElastic;
use crate::math::D2;
use crate::solver::Damping;
use crate::switching::PairView;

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

/// Breaks a linked pair whose stretch exceeds a threshold (tension or compression).
struct Stretch(Real);
impl<D: Dim> SwitchingCriterion<D> for Stretch {
    fn breaks(&self, pair: &PairView<'_, D>) -> bool {
        pair.stretch.abs() > self.0
    }
}

const D: Real = 1e-3;

/// Square packing of `nx` x `ny` automata of size `D`, unit thickness.
fn square(nx: usize, ny: usize) -> Packing<D2> {
    crate::test_packings::square(nx, ny, D, 0.0)
}

fn al() -> IsotropicElastic {
    IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap()
}

fn fixed(name: &str, a: u32, v: [Profile; 2]) -> VelocityBc {
    let [x, y] = v;
    VelocityBc {
        name: name.into(),
        group: vec![a],
        components: vec![Some(x), Some(y)],
        fix_rotation: true,
    }
}

/// Two automata, one unlinked pair along y, both driven: the upper one moves down,
/// up past the start, and down again. The contact force is a single-valued function
/// of the approach: zero at any separation, the same linear law in compression on
/// loading, unloading and reloading (gap memory closes it where it opened).
#[test]
fn unlinked_pair_resists_compression_only() {
    let packing = square(1, 2);
    let dt = 1e-8;
    let v = 0.05;
    let t = 200.0 * dt;
    let mut s = Solver::new(
        &packing,
        Elastic(al()),
        Stretch(Real::INFINITY),
        SolverConfig::new(StressMode::PlaneStress, dt),
    )
    .unwrap();
    s.pairs.state[0] = pair_state::UNLINKED;
    s.add_velocity_bc(fixed(
        "lo",
        0,
        [Profile::Constant(0.0), Profile::Constant(0.0)],
    ))
    .unwrap();
    let table = vec![
        [0.0, -v],
        [t, -v],
        [t, v],
        [4.0 * t, v],
        [4.0 * t, -v],
        [7.0 * t, -v],
    ];
    s.add_velocity_bc(fixed(
        "hi",
        1,
        [Profile::Constant(0.0), Profile::Table(table)],
    ))
    .unwrap();
    let mut curve = Vec::new();
    for _ in 0..1400 {
        s.advance().unwrap();
        let u = D2::component(&s.automata.pos[1], 1) - D;
        curve.push((u, D2::component(&s.automata.force[1], 1), s.pairs.gap[0]));
    }
    let mut k_fit = None;
    let mut compressed = 0;
    for &(u, f, gap) in &curve {
        if u > 1e-3 * v * dt {
            assert_eq!(f, 0.0, "tension force {f} N at separation {u} m");
            assert!(
                (gap - u).abs() <= 1e-6 * u,
                "gap {gap} m at separation {u} m"
            );
        } else if u < -1e-3 * v * dt {
            compressed += 1;
            // Force on the upper automaton pushes it up (compression).
            assert!(f > 0.0);
            let k = f / -u;
            let k0 = *k_fit.get_or_insert(k);
            assert!((k - k0).abs() <= 1e-6 * k0, "stiffness {k} vs {k0}");
        }
    }
    assert!(compressed > 300, "{compressed} compressed steps");
}

/// An unlinked pair pre-compressed to `sigma0` and sheared by a prescribed tangential
/// motion: elastic shear up to `mu_s sigma0`, then slip at `mu_k sigma0`; the friction
/// account holds the slip work `mu_k sigma0 S slip` plus the energy released by the
/// static-to-kinetic drop; the energy balance closes.
#[test]
fn coulomb_friction_static_then_kinetic() {
    let packing = square(1, 2);
    let dt = 1e-8;
    let v = 1e-2;
    let (mu_s, mu_k) = (0.6, 0.4);
    let sigma0 = 1e7;
    let mut cfg = SolverConfig::new(StressMode::PlaneStress, dt);
    cfg.friction = Friction::new(mu_s, mu_k).unwrap();
    let mut s = Solver::new(&packing, Elastic(al()), Stretch(Real::INFINITY), cfg).unwrap();
    s.pairs.state[0] = pair_state::UNLINKED;
    s.pairs.sigma[0] = -sigma0;
    s.add_velocity_bc(fixed(
        "lo",
        0,
        [Profile::Constant(0.0), Profile::Constant(0.0)],
    ))
    .unwrap();
    s.add_velocity_bc(fixed(
        "hi",
        1,
        [Profile::Constant(v), Profile::Constant(0.0)],
    ))
    .unwrap();
    let c = s.pairs.constants(0).compliance;
    let area = s.pairs.constants(0).area;
    let x1 = mu_s * sigma0 * c;
    let steps = (10.0 * x1 / (v * dt)) as usize;
    let mut peak: Real = 0.0;
    let mut slid = false;
    let e0 = s.energy_balance();
    for n in 1..=steps {
        s.advance().unwrap();
        let tau = s.pairs.tau[0].norm();
        let sig = -s.pairs.sigma[0];
        peak = peak.max(tau / sig);
        let x = n as Real * v * dt;
        if x < 0.9 * x1 {
            assert!((tau - x / c).abs() <= 2e-3 * tau, "elastic shear {tau} Pa");
            assert_eq!(s.pairs.state[0], pair_state::UNLINKED);
        }
        if s.pairs.state[0] == pair_state::SLIDING {
            slid = true;
            assert!((tau - mu_k * sig).abs() <= 1e-12 * tau, "kinetic cap");
            // Tangential part of the force on the upper automaton.
            let n = s.pairs.normal[0];
            let f = s.automata.force[1];
            let ft = (f - n * n.dot(&f)).norm();
            assert!((ft - mu_k * sig * area).abs() <= 1e-9 * ft, "{ft} N");
        }
    }
    assert!(slid);
    assert!(
        peak <= mu_s * (1.0 + 1e-12) && peak >= mu_s * (1.0 - 2e-3),
        "peak {peak}"
    );
    let x_end = steps as Real * v * dt;
    let expected = area
        * (mu_k * sigma0 * (x_end - x1) + 0.5 * c * sigma0 * sigma0 * (mu_s * mu_s - mu_k * mu_k));
    let got = s.energy.friction;
    assert!(
        (got - expected).abs() <= 1e-2 * expected,
        "friction {got} J vs {expected} J"
    );
    let drift = (s.energy_balance() - e0).abs();
    assert!(drift <= 1e-3 * expected, "balance drift {drift} J");
}

fn random(seed: &mut u64) -> Real {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as Real / (1u64 << 53) as Real - 0.5
}

/// A free block with random velocities and spins and a low breaking stretch
/// fragments, and the fragments collide: momentum and angular momentum are
/// conserved, the mechanical energy (kinetic plus stored) does not grow, and nothing
/// becomes non-finite. (The balance is not tight here: a contact that closes within a
/// step loads only with the closing part of the step, while velocity Verlet uses the
/// end-of-step force, an O(dt) error per impact.)
#[test]
fn fragmentation_conserves_momentum_and_does_not_create_energy() {
    let packing = square(8, 8);
    let dt = 2e-8;
    let mut s = Solver::new(
        &packing,
        Elastic(al()),
        Stretch(2e-4),
        SolverConfig::new(StressMode::PlaneStrain, dt),
    )
    .unwrap();
    let mut seed = 0x9e3779b97f4a7c15u64;
    for a in 0..s.automata.len() {
        let v = D2::vector(&[random(&mut seed), random(&mut seed)]) * 4.0;
        s.automata.vel[a] = v;
        s.automata.angvel[a] = random(&mut seed) * 4e3;
    }
    let p0 = s.momentum();
    let l0 = s.angular_momentum();
    let k0 = s.kinetic_energy();
    let mut mech_max: Real = k0;
    for _ in 0..4000 {
        s.advance().unwrap();
        let mech = s.kinetic_energy() + s.energy.pair_work;
        mech_max = mech_max.max(mech);
    }
    s.check_finite().unwrap();
    let broken = s.broken_pairs();
    assert!(broken > 20, "only {broken} pairs broke");
    assert!(s.energy.fracture > 0.0);
    let dp = (s.momentum() - p0).norm();
    let scale: Real = (0..s.automata.len())
        .map(|a| s.automata.mass[a] * s.automata.vel[a].norm())
        .sum();
    assert!(dp <= 1e-12 * scale, "momentum change {dp}");
    let dl = (s.angular_momentum() - l0).abs();
    assert!(
        dl <= 1e-10 * scale * 8.0 * D,
        "angular momentum change {dl}"
    );
    assert!(
        mech_max <= k0 * (1.0 + 1e-2),
        "mechanical energy grew to {mech_max} from {k0}"
    );
}

/// A block in uniform expansion `v = rate x` with a low breaking stretch breaks up
/// without re-contact: the energy balance with the fracture account stays closed
/// through fracture (breaking moves stored energy to the fracture account, it never
/// creates any), and the mechanical energy falls by at least what fracture took.
#[test]
fn fracture_keeps_the_energy_balance() {
    let packing = square(10, 10);
    let dt = 2e-8;
    let mut s = Solver::new(
        &packing,
        Elastic(al()),
        Stretch(1e-4),
        SolverConfig::new(StressMode::PlaneStrain, dt),
    )
    .unwrap();
    let rate = 200.0;
    let mut seed = 12345u64;
    for a in 0..s.automata.len() {
        let x = s.automata.pos[a];
        s.automata.vel[a] = x * rate + D2::vector(&[random(&mut seed), random(&mut seed)]) * 0.02;
    }
    let k0 = s.kinetic_energy();
    let mut drift: Real = 0.0;
    for _ in 0..3000 {
        s.advance().unwrap();
        drift = drift.max((s.energy_balance() - k0).abs());
    }
    let broken = s.broken_pairs();
    assert!(2 * broken as usize > s.pairs.len(), "{broken} pairs broke");
    assert!(
        s.energy.fracture > 1e-3 * k0,
        "fracture took {} J",
        s.energy.fracture
    );
    // Measured 3.9e-4 k0 (velocity Verlet's bounded oscillation at dt = 0.15 dt_crit);
    // 5.7e-3 k0 if the breaking step is not re-booked with the post-switch forces.
    assert!(drift <= 1e-3 * k0, "balance drift {drift} J of {k0} J");
    let mech = s.kinetic_energy() + s.energy.pair_work;
    assert!(mech <= k0 - s.energy.fracture * (1.0 - 1e-6) + 1e-6 * k0);
}

/// A block pressed on a plate through an unlinked interface, then dragged sideways:
/// it starts to slide when the tangential force reaches `mu` times the normal force
/// and keeps sliding at that ratio (formulation 9.1; 5 %). (With `mu_s > mu_k` the
/// elastic block stick-slips between the two limits; the two-automaton test above
/// checks both limits.)
#[test]
fn block_slides_at_mu_times_the_normal_force() {
    let (nx, ny) = (6, 4);
    let packing = square(nx, ny);
    let dt = 5e-8;
    let mu = 0.45;
    let mut cfg = SolverConfig::new(StressMode::PlaneStress, dt);
    cfg.friction = Friction::new(mu, mu).unwrap();
    cfg.damping = Damping {
        local: 0.3,
        viscous: 0.0,
    };
    let mut s = Solver::new(&packing, Elastic(al()), Stretch(Real::INFINITY), cfg).unwrap();
    // The interface: vertical pairs between rows 1 and 2.
    for k in 0..s.pairs.len() {
        let [i, j] = s.pairs.ij[k];
        if i as usize / nx == 1 && j as usize / nx == 2 {
            s.pairs.state[k] = pair_state::UNLINKED;
        }
    }
    let row = |y: usize| (0..nx as u32).map(|x| y as u32 * nx as u32 + x).collect();
    s.add_velocity_bc(VelocityBc {
        name: "plate".into(),
        group: row(0),
        components: vec![Some(Profile::Constant(0.0)), Some(Profile::Constant(0.0))],
        fix_rotation: true,
    })
    .unwrap();
    let (vy, t1) = (0.01, 3e-5);
    let (vx, t2, ramp) = (0.01, 6e-5, 1e-5);
    s.add_velocity_bc(VelocityBc {
        name: "block".into(),
        group: row(ny - 1),
        components: vec![
            Some(Profile::Table(vec![[0.0, 0.0], [t2, 0.0], [t2 + ramp, vx]])),
            Some(Profile::Table(vec![
                [0.0, -vy],
                [t1, -vy],
                [t1 + ramp, 0.0],
            ])),
        ],
        fix_rotation: true,
    })
    .unwrap();
    let steps = ((t2 + 4e-4) / dt) as usize;
    let mut peak: Real = 0.0;
    let mut late = Vec::new();
    for n in 0..steps {
        s.advance().unwrap();
        let r = s.reactions[1];
        let (rx, ry) = (D2::component(&r, 0).abs(), D2::component(&r, 1).abs());
        if s.time > t2 {
            peak = peak.max(rx / ry);
        }
        if n > 3 * steps / 4 {
            late.push(rx / ry);
        }
    }
    let sliding = late.iter().sum::<Real>() / late.len() as Real;
    let slid = (0..s.pairs.len())
        .filter(|&k| s.pairs.state[k] == pair_state::SLIDING)
        .count();
    assert_eq!(slid, nx, "every interface contact slides");
    eprintln!("block on plate: peak {peak:.4}, sliding {sliding:.4}, mu {mu}");
    assert!((peak - mu).abs() <= 0.05 * mu, "peak ratio {peak}");
    assert!((sliding - mu).abs() <= 0.05 * mu, "sliding ratio {sliding}");
}
