//! Tests of the search for new contacts on hand-built packings: the cell list against a
//! brute-force search, no search without it, and two blocks colliding.

use super::*;
use crate::material::IsotropicElastic;
use crate::math::{D2, D3};
use crate::packing::PairGeometry;
use crate::switching::PairView;
use crate::test_packings::{cubic, square};
use proptest::prelude::*;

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

/// Active, but breaks nothing: unlinked contacts only.
struct Unbreakable;
impl<D: Dim> SwitchingCriterion<D> for Unbreakable {
    fn breaks(&self, _pair: &PairView<'_, D>) -> bool {
        false
    }
}

const DS: Real = 1e-3;

fn al() -> IsotropicElastic {
    IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap()
}

fn contact_config(mode: StressMode, dt: Real, on: bool) -> SolverConfig {
    let mut c = SolverConfig::new(mode, dt);
    c.friction = Friction::new(0.0, 0.0).unwrap();
    c.new_contacts.enabled = on;
    c
}

/// All pairs `i < j` closer than `d_i/2 + d_j/2 + skin` that are not pairs yet, by
/// comparing every two automata.
fn brute_force<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
    s: &Solver<D, R, S>,
) -> Vec<[u32; 2]> {
    let pos = &s.automata.pos;
    let c = &s.contacts;
    let mut out = Vec::new();
    for i in 0..pos.len() {
        for j in i + 1..pos.len() {
            let reach = c.contact_distance(i, j) + c.skin;
            let paired = s.pairs.ij.contains(&[i as u32, j as u32]);
            if !paired && (pos[j] - pos[i]).norm() < reach {
                out.push([i as u32, j as u32]);
            }
        }
    }
    out
}

/// A packing of `n` automata at the given positions (m) with pairs between the
/// consecutive automata `k` with `link[k]` (face `d` times `d`, or `d^2`, lever arms
/// `d/2`).
fn scattered<D: Dim>(positions: Vec<D::Vector>, link: &[bool]) -> Packing<D> {
    let n = positions.len();
    let pairs = (0..n.saturating_sub(1))
        .filter(|&k| link[k % link.len()])
        .map(|k| PairGeometry {
            i: k as u32,
            j: k as u32 + 1,
            area: DS * DS,
            q0: [0.5 * DS, 0.5 * DS],
            face_inertia: DS.powi(4) / 12.0,
            face_polar: 0.0,
        })
        .collect();
    Packing {
        lattice: "test".into(),
        spacing: DS,
        thickness: 1.0,
        volumes: vec![DS.powi(D::N as i32); n],
        materials: vec![0; n],
        positions,
        pairs,
    }
}

fn check_against_brute_force<D: Dim>(coords: &[Real], link: &[bool], skin: Real) {
    let positions: Vec<D::Vector> = coords
        .chunks_exact(D::N)
        .map(|c| D::vector(&c.iter().map(|x| x * DS).collect::<Vec<_>>()))
        .collect();
    let packing = scattered::<D>(positions, link);
    let mode = if D::N == 3 {
        StressMode::ThreeD
    } else {
        StressMode::PlaneStrain
    };
    let mut cfg = contact_config(mode, 1e-9, true);
    cfg.new_contacts.skin = skin;
    let mut s = Solver::new(&packing, Elastic(al()), Unbreakable, cfg).unwrap();
    let expect = brute_force(&s);
    assert_eq!(s.contact_candidates(), expect);
    // A build appends exactly those, after the packing's pairs; nothing is left.
    s.rebuild_contacts();
    assert_eq!(&s.pairs.ij[packing.pairs.len()..], &expect[..]);
    assert!(s.contact_candidates().is_empty());
    assert!(s.pairs.state[packing.pairs.len()..]
        .iter()
        .all(|&st| st == pair_state::UNLINKED));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The cell list finds the same pairs as the comparison of every two automata, on
    /// random clouds (clustered and spread out, with random existing pairs).
    #[test]
    fn search_matches_brute_force_2d(
        coords in prop::collection::vec(-4.0..4.0f64, 2..240),
        link in prop::collection::vec(any::<bool>(), 1..8),
        skin in 0.05..1.5f64,
    ) {
        check_against_brute_force::<D2>(&coords[..coords.len() / 2 * 2], &link, skin);
    }

    #[test]
    fn search_matches_brute_force_3d(
        coords in prop::collection::vec(-3.0..3.0f64, 3..360),
        link in prop::collection::vec(any::<bool>(), 1..8),
        skin in 0.05..1.5f64,
    ) {
        check_against_brute_force::<D3>(&coords[..coords.len() / 3 * 3], &link, skin);
    }
}

/// A sparse cloud (two far clusters): the cell grid is capped, results still exact.
#[test]
fn search_handles_far_apart_clusters() {
    let mut coords = vec![0.0, 0.0, 0.9, 0.1, 1e7, 0.0, 1e7 + 0.5, 0.3];
    coords.extend([3.0, 3.0, 3.9, 3.0]);
    check_against_brute_force::<D2>(&coords, &[false], 0.25);
}

/// Two `nx x ny` square blocks, the second `gap` (m) beyond contact along x; block
/// velocities `+v` and `-v` along x.
fn square_blocks(nx: usize, ny: usize, gap: Real) -> Packing<D2> {
    let a = square(nx, ny, DS, 0.0);
    a.joined(&a, &D2::vector(&[nx as Real * DS + gap, 0.0]))
}

fn cube_blocks(n: usize, gap: Real) -> Packing<D3> {
    let a = cubic(n, DS, || 0.0);
    a.joined(&a, &D3::vector(&[n as Real * DS + gap, 0.0, 0.0]))
}

/// What a collision run measured.
struct Impact {
    /// Largest `|P - P0|` over the run over `M v`.
    momentum: Real,
    /// Largest change of angular momentum over `M v L`.
    angular: Real,
    /// Largest `(E - E0) / E0`, and the final one.
    growth: Real,
    change: Real,
    /// Largest growth of [`Solver::shadow_energy`] over `E0`.
    shadow: Real,
    /// Relative velocity of the block centres after over before.
    restitution: Real,
    /// Whether the blocks' centres passed each other.
    passed: bool,
    builds: u64,
    contacts: usize,
    steps: u64,
}

/// Runs two blocks (the first and second half of `packing`) at `+v` and `-v` along x
/// (m/s) with a time step of `f` times the stable estimate, until `gap` (m) is closed,
/// the contact over and as long again; without the search, until they passed.
fn collide<D: Dim>(
    packing: &Packing<D>,
    mode: StressMode,
    on: bool,
    v: Real,
    gap: Real,
    f: Real,
) -> Impact {
    let probe = Solver::new(
        packing,
        Elastic(al()),
        Unbreakable,
        contact_config(mode, 1e-9, on),
    )
    .unwrap();
    let dt = f * probe.stable_time_step();
    let mut s = Solver::new(
        packing,
        Elastic(al()),
        Unbreakable,
        contact_config(mode, dt, on),
    )
    .unwrap();
    let n = s.automata.owned;
    let half = n / 2;
    for a in 0..n {
        let sign = if a < half { 1.0 } else { -1.0 };
        s.automata.vel[a].set(0, sign * v);
    }
    let mass: Real = s.automata.mass[..n].iter().sum();
    let centre = |s: &Solver<D, Elastic, Unbreakable>, lo: usize, hi: usize| -> (Real, Real) {
        let a = &s.automata;
        let m: Real = a.mass[lo..hi].iter().sum();
        let x: Real = (lo..hi).map(|k| a.mass[k] * a.pos[k].get(0)).sum();
        let u: Real = (lo..hi).map(|k| a.mass[k] * a.vel[k].get(0)).sum();
        (x / m, u / m)
    };
    let (xa0, va0) = centre(&s, 0, half);
    let (xb0, vb0) = centre(&s, half, n);
    let p0 = s.momentum();
    let l0 = s.angular_momentum();
    let e0 = s.energy_balance();
    let length = xb0 - xa0;
    let cp = al().split(mode).p_wave;
    // Closing the gap, the contact (2L / c with L about half the centre distance), and
    // twice as long again; without contacts, until the centres have passed.
    let time = if on {
        0.5 * gap / v + 3.0 * length / cp
    } else {
        0.6 * length / v
    };
    let steps = (time / dt) as u64;
    let mut imp = Impact {
        momentum: 0.0,
        angular: 0.0,
        growth: 0.0,
        change: 0.0,
        shadow: 0.0,
        restitution: 0.0,
        passed: false,
        builds: 0,
        contacts: 0,
        steps,
    };
    let w0 = s.shadow_energy();
    for _ in 0..steps {
        s.advance().unwrap();
        imp.shadow = imp.shadow.max((s.shadow_energy() - w0) / e0);
        let dp = s.momentum() - p0;
        imp.momentum = imp.momentum.max(dp.norm() / (mass * v));
        let dl = s.angular_momentum() - l0;
        imp.angular = imp.angular.max(dl.norm() / (mass * v * length));
        imp.growth = imp.growth.max((s.energy_balance() - e0) / e0);
        let (xa, _) = centre(&s, 0, half);
        let (xb, _) = centre(&s, half, n);
        imp.passed |= xa >= xb;
        assert!(s.kinetic_energy().is_finite(), "non-finite state");
    }
    assert_eq!(s.automata.owned, n, "automata lost");
    let (_, va) = centre(&s, 0, half);
    let (_, vb) = centre(&s, half, n);
    imp.change = (s.energy_balance() - e0) / e0;
    imp.restitution = (vb - va) / (va0 - vb0);
    imp.builds = s.contact_builds();
    imp.contacts = s.pairs.len() - s.lattice_pairs();
    // No contact is still closed at the end.
    if on {
        assert!(
            (s.lattice_pairs()..s.pairs.len()).all(|k| !s.pairs.active[k]),
            "contacts still closed after the rebound"
        );
    }
    imp
}

fn report(name: &str, i: &Impact) {
    eprintln!(
        "{name}: {} steps, momentum {:.1e}, angular momentum {:.1e}, max energy growth \
         {:.2e} (without Verlet's F^2 term {:.2e}), final change {:.2e}, restitution {:.4}, {} builds, \
         {} contacts in the list",
        i.steps,
        i.momentum,
        i.angular,
        i.growth,
        i.shadow,
        i.change,
        i.restitution,
        i.builds,
        i.contacts
    );
}

/// Energy never grows: the shadow energy (the balance less Verlet's telescoping
/// `F^2` term) to round-off; the balance itself by at most that term.
fn assert_energy(i: &Impact) {
    assert!(i.shadow < 1e-12, "shadow energy grew by {:.2e}", i.shadow);
    assert!(i.growth < 1e-2, "energy balance grew by {:.2e}", i.growth);
}

/// Without the search two blocks pass through each other; with it they collide and
/// rebound with momentum and angular momentum conserved to round-off, energy never
/// growing and the velocities reversed as a 1D elastic impact of equal bodies predicts.
#[test]
fn square_blocks_collide_only_with_the_search() {
    let gap = 0.1 * DS;
    let packing = square_blocks(16, 4, gap);
    let v = 5.0;
    let through = collide(&packing, StressMode::PlaneStress, false, v, gap, 0.5);
    assert!(
        through.passed,
        "blocks without the search must pass through"
    );
    assert_eq!(through.builds, 0);
    let hit = collide(&packing, StressMode::PlaneStress, true, v, gap, 0.5);
    report("square 2D", &hit);
    assert!(!hit.passed, "blocks with the search passed through");
    assert!(hit.momentum < 1e-12, "momentum {:.2e}", hit.momentum);
    assert!(hit.angular < 1e-12, "angular momentum {:.2e}", hit.angular);
    assert_energy(&hit);
    assert!(
        hit.restitution > 0.8 && hit.restitution < 1.0 + 1e-3,
        "restitution {:.4}",
        hit.restitution
    );
}

#[test]
fn cubes_collide_only_with_the_search() {
    let gap = 0.1 * DS;
    let packing = cube_blocks(5, gap);
    let v = 5.0;
    let through = collide(&packing, StressMode::ThreeD, false, v, gap, 0.5);
    assert!(through.passed);
    for f in [0.5, 0.3] {
        let hit = collide(&packing, StressMode::ThreeD, true, v, gap, f);
        report(&format!("simple cubic 3D at {f} of the stable step"), &hit);
        assert!(!hit.passed);
        assert!(hit.momentum < 1e-12, "momentum {:.2e}", hit.momentum);
        assert!(hit.angular < 1e-12, "angular momentum {:.2e}", hit.angular);
        assert_energy(&hit);
        assert!(
            hit.restitution > 0.5 && hit.restitution < 1.0 + 1e-3,
            "restitution {:.4}",
            hit.restitution
        );
    }
}

/// No search without the switch or without a criterion: no build, no time spent, the
/// pair list untouched; enabling it without a criterion is refused.
#[test]
fn no_search_unless_enabled() {
    let packing = square_blocks(4, 2, 0.1 * DS);
    let mode = StressMode::PlaneStress;
    let mut s = Solver::new(
        &packing,
        Elastic(al()),
        Unbreakable,
        contact_config(mode, 1e-8, false),
    )
    .unwrap();
    s.run(50).unwrap();
    assert_eq!(s.contact_builds(), 0);
    assert_eq!(s.timers.contacts, 0.0);
    assert_eq!(s.pairs.len(), packing.pairs.len());
    let e = Solver::new(
        &packing,
        Elastic(al()),
        Never,
        contact_config(mode, 1e-8, true),
    )
    .err()
    .expect("refused")
    .to_string();
    assert!(e.contains("switching criterion"), "{e}");
    let mut cfg = contact_config(mode, 1e-8, true);
    cfg.new_contacts.skin = -1.0;
    let e = Solver::new(&packing, Elastic(al()), Unbreakable, cfg)
        .err()
        .expect("refused")
        .to_string();
    assert!(e.contains("skin"), "{e}");
}

/// A new contact between two automata of one square lattice gets the lattice pair's
/// distance, face area, lever arms and compliance.
#[test]
fn new_contact_has_the_lattice_pair_geometry() {
    let packing = square_blocks(3, 1, 0.05 * DS);
    let mut s = Solver::new(
        &packing,
        Elastic(al()),
        Unbreakable,
        contact_config(StressMode::PlaneStress, 1e-8, true),
    )
    .unwrap();
    s.rebuild_contacts();
    let m = packing.pairs.len();
    assert_eq!(&s.pairs.ij[m..], &[[2, 3]]);
    let k = m;
    assert!((s.pairs.dist0[k] - DS).abs() < 1e-15);
    assert!((s.pairs.gap[k] - 0.05 * DS).abs() < 1e-15);
    let (pk, p0) = (s.pairs.constants(k), s.pairs.constants(0));
    assert_eq!(pk.area, p0.area);
    assert_eq!(pk.q0, p0.q0);
    assert_eq!(pk.compliance, p0.compliance);
    assert_eq!(pk.couple_stiffness, [0.0, 0.0]);
    assert!(!s.pairs.active[k]);
}

/// Rebuilds happen only after half a skin of motion, and far open contacts are dropped.
#[test]
fn rebuilds_follow_the_displacement_and_far_contacts_are_dropped() {
    let packing = square_blocks(2, 1, 0.05 * DS);
    let dt = 1e-8;
    let mut s = Solver::new(
        &packing,
        Elastic(al()),
        Unbreakable,
        contact_config(StressMode::PlaneStress, dt, true),
    )
    .unwrap();
    // The blocks fly apart at 100 m/s each.
    let v = 100.0;
    for a in 0..4 {
        s.automata.vel[a].set(0, if a < 2 { -v } else { v });
    }
    s.advance().unwrap();
    assert_eq!(s.contact_builds(), 1);
    assert_eq!(s.pairs.len(), 3, "the facing automata are a contact");
    // Half the skin (0.125 d) of motion takes 125 steps of 1e-8 s at 100 m/s.
    let half = 0.5 * s.contact_skin();
    let steps = (half / (v * dt)).round() as u64;
    assert_eq!(steps, 125);
    s.run(steps - 2).unwrap();
    assert_eq!(s.contact_builds(), 1, "rebuilt before half a skin");
    s.run(4).unwrap();
    assert_eq!(s.contact_builds(), 2, "not rebuilt after half a skin");
    // Apart by 0.05 d + 2 * 0.125 d = 0.3 d > the skin: dropped.
    assert_eq!(s.pairs.len(), 2, "the far open contact was not dropped");
}

/// A run with new contacts continues bit for bit from a snapshot taken mid-impact.
#[test]
fn snapshot_with_contacts_continues_bit_for_bit() {
    let packing = square_blocks(6, 3, 0.05 * DS);
    let mode = StressMode::PlaneStress;
    let make = || {
        let mut s = Solver::new(
            &packing,
            Elastic(al()),
            Unbreakable,
            contact_config(mode, 2e-8, true),
        )
        .unwrap();
        let n = s.automata.owned;
        for a in 0..n {
            s.automata.vel[a].set(0, if a < n / 2 { 5.0 } else { -5.0 });
        }
        s
    };
    let mut a = make();
    a.run(300).unwrap();
    let snap = a.export_snapshot(|_, _| {});
    assert!(a.pairs.len() > packing.pairs.len());
    assert!(a.pairs.active[packing.pairs.len()..].iter().any(|&x| x));
    a.run(400).unwrap();
    let mut b = make();
    b.import_snapshot(&snap, |_| ()).unwrap();
    b.run(400).unwrap();
    assert_eq!(a.pairs.ij, b.pairs.ij);
    assert_eq!(a.contact_builds(), b.contact_builds());
    for k in 0..a.automata.len() {
        assert_eq!(a.automata.pos[k], b.automata.pos[k]);
        assert_eq!(a.automata.vel[k], b.automata.vel[k]);
    }
    assert_eq!(a.energy, b.energy);
}
