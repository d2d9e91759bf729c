//! The parallel passes give bit-identical results on one and on two threads.

use super::par::CHUNK;
use super::*;
use crate::material::IsotropicElastic;
use crate::math::{SymTensor, D2, D3};
use crate::switching::PairView;

/// Elastic response with a toy radial return (`M = min(1, k / |dev s|)`), so the plastic
/// passes run too; material 1 yields at a lower `k`, so a zone of it yields alone.
struct Toy {
    e: IsotropicElastic,
    plastic: bool,
    /// Materials of the response (3, or 1 for the kernels' single-material path; the
    /// test packings use material 0 only).
    materials: usize,
}

/// The toy's `k`: material 1 yields first, then material 2.
fn toy_yield(id: u16) -> Real {
    match id {
        1 => 2e4,
        2 => 3e4,
        _ => 2e5,
    }
}
impl<D: Dim> ResponseFunction<D> for Toy {
    type State = Real;
    const HAS_CORRECTION: bool = true;
    fn materials(&self) -> usize {
        self.materials
    }
    fn elastic(&self, _id: u16) -> &IsotropicElastic {
        &self.e
    }
    fn return_factor(&self, id: u16, trial: &D::Sym, state: &mut Real, _dt: Real) -> Real {
        if !self.plastic {
            return 1.0;
        }
        let dev = trial.deviator();
        let j = SymTensor::norm(&dev);
        let k = toy_yield(id);
        if j > k {
            *state += 1.0;
            k / j
        } else {
            1.0
        }
    }
}

/// Uniform numbers in `[-0.5, 0.5)` from a linear congruential generator.
fn uniform(mut seed: u64) -> impl FnMut() -> Real {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as Real / (1u64 << 53) as Real) - 0.5
    }
}

/// Advances `steps` steps on a pool of `threads` threads.
fn run_on<D: Dim, S: SwitchingCriterion<D>>(threads: usize, s: &mut Solver<D, Toy, S>, steps: u64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| s.run(steps)).unwrap();
}

/// A jittered simple-cubic block of `n^3` automata (more than one parallel chunk).
fn block(n: usize, d: Real) -> Packing<D3> {
    let mut rnd = uniform(12345);
    crate::test_packings::cubic(n, d, move || 0.02 * rnd())
}

/// Positions, angular velocities, pair normal forces and pair work of a run.
type Outcome = (Vec<[Real; 3]>, Vec<[Real; 3]>, Vec<Real>, Real);

/// Runs 30 steps of a block with random initial velocities and spins on `threads`
/// threads; returns positions, angular velocities, pair forces and the pair work.
fn run(threads: usize, plastic: bool) -> Outcome {
    run_with(threads, plastic, Never).0
}

/// Breaks a linked pair whose stretch exceeds a threshold.
struct Stretch(Real);
impl SwitchingCriterion<D3> for Stretch {
    fn breaks(&self, pair: &PairView<'_, D3>) -> bool {
        pair.stretch.abs() > self.0
    }
}

/// [`run`] with a switching criterion; also returns the pair states.
fn run_with<S: SwitchingCriterion<D3>>(
    threads: usize,
    plastic: bool,
    criterion: S,
) -> (Outcome, Vec<u8>) {
    let s = stepped(18, threads, plastic, criterion);
    let v = |x: &Vec<<D3 as Dim>::Vector>| x.iter().map(|p| [p.x, p.y, p.z]).collect();
    (
        (
            v(&s.automata.pos),
            v(&s.automata.angvel),
            s.pairs.sigma.clone(),
            s.energy.pair_work,
        ),
        s.pairs.state.clone(),
    )
}

/// A jittered block of `n^3` automata with random initial velocities and spins after 30
/// steps on `threads` threads.
fn stepped<S: SwitchingCriterion<D3>>(
    n: usize,
    threads: usize,
    plastic: bool,
    criterion: S,
) -> Solver<D3, Toy, S> {
    stepped_lanes(
        n,
        threads,
        plastic,
        criterion,
        Lanes::Wide,
        MeanStressScheme::default(),
    )
}

/// How the pair passes of a test run go: one pair at a time, four at a time with the
/// AVX2 build of the kernels, or four at a time with the widest build the processor has
/// (the solver's default).
#[derive(Clone, Copy, Debug)]
enum Lanes {
    One,
    Avx2,
    Wide,
}

impl Lanes {
    fn set<D: Dim, S: SwitchingCriterion<D>>(self, s: &mut Solver<D, Toy, S>) {
        s.lane_passes = !matches!(self, Lanes::One);
        s.wide_lanes = matches!(self, Lanes::Wide);
    }
}

/// [`stepped`], with the pair passes run as `lanes` says,
/// and the pivot solved by `scheme`.
fn stepped_lanes<S: SwitchingCriterion<D3>>(
    n: usize,
    threads: usize,
    plastic: bool,
    criterion: S,
    lanes: Lanes,
    scheme: MeanStressScheme,
) -> Solver<D3, Toy, S> {
    let toy = |e| Toy {
        e,
        plastic,
        materials: 3,
    };
    stepped_toy(block(n, 1e-3), threads, toy, criterion, lanes, scheme)
}

/// [`stepped_lanes`] on `packing`, with the response `toy` of the elastic constants.
fn stepped_toy<S: SwitchingCriterion<D3>>(
    packing: Packing<D3>,
    threads: usize,
    toy: impl Fn(IsotropicElastic) -> Toy,
    criterion: S,
    lanes: Lanes,
    scheme: MeanStressScheme,
) -> Solver<D3, Toy, S> {
    let e = IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap();
    let mut cfg = SolverConfig::new(StressMode::ThreeD, 5e-8);
    cfg.mean_stress = scheme;
    let mut s: Solver<D3, Toy, S> = Solver::new(&packing, toy(e), criterion, cfg).unwrap();
    lanes.set(&mut s);
    let mut rnd = uniform(99);
    for a in 0..s.automata.len() {
        s.automata.vel[a] = D3::vector(&[rnd(), rnd(), rnd()]) * 0.1;
        s.automata.angvel[a] = D3::vector(&[rnd(), rnd(), rnd()]) * 100.0;
    }
    run_on(threads, &mut s, 30);
    s
}

/// The plastic corrector on a block of 12 pairs, fewer than one chunk.
#[test]
fn tiny_plastic_block_yields() {
    let s = stepped(2, 1, true, Never);
    assert_eq!(s.pairs.len(), 12);
    assert!(s.automata.state.iter().any(|&x| x > 0.0), "nothing yielded");
}

#[test]
fn one_and_two_threads_are_bit_identical() {
    for plastic in [false, true] {
        let one = run(1, plastic);
        let two = run(2, plastic);
        assert!(one.2.iter().any(|&x| x != 0.0));
        assert_eq!(one, two, "plastic = {plastic}");
    }
}

/// Switching decides in parallel; the broken set and every force are the same on one
/// and two threads.
#[test]
fn fracture_is_bit_identical_on_one_and_two_threads() {
    let one = run_with(1, false, Stretch(8e-6));
    let two = run_with(2, false, Stretch(8e-6));
    let broken = one.1.iter().filter(|&&x| x != 0).count();
    assert!(broken > 0 && broken < one.1.len(), "{broken} broken");
    assert_eq!(one, two);
}

/// The Chebyshev-accelerated pivot sweeps (its spectral bound of kept coefficients, and
/// the row-sum bound rebuilt every step with switching) give the same bits on one and
/// two threads.
#[test]
fn chebyshev_sweeps_are_bit_identical_on_one_and_two_threads() {
    let scheme = MeanStressScheme::Chebyshev {
        tol: 3e-4,
        max_sweeps: 50,
    };
    let a = stepped_lanes(18, 1, true, Never, Lanes::Wide, scheme);
    let b = stepped_lanes(18, 2, true, Never, Lanes::Wide, scheme);
    assert!(a.last_sweeps > 1);
    assert_same_bits(&a, &b, "chebyshev, plastic");
    let a = stepped_lanes(18, 1, false, Stretch(8e-6), Lanes::Wide, scheme);
    let b = stepped_lanes(18, 2, false, Stretch(8e-6), Lanes::Wide, scheme);
    assert!(a.pairs.state.iter().any(|&x| x != 0));
    assert_same_bits(&a, &b, "chebyshev, switching");
}

/// Asserts that two solvers hold the same pair and automaton state and energies, bit
/// for bit.
fn assert_same_bits<D: Dim, S: SwitchingCriterion<D>>(
    a: &Solver<D, Toy, S>,
    b: &Solver<D, Toy, S>,
    case: &str,
) {
    let (p, q) = (&a.pairs, &b.pairs);
    assert_eq!(p.sigma, q.sigma, "sigma, {case}");
    assert_eq!(p.tau, q.tau, "tau, {case}");
    assert_eq!(p.couple, q.couple, "couple, {case}");
    assert_eq!(p.normal, q.normal, "normal, {case}");
    assert_eq!(p.dist, q.dist, "dist, {case}");
    assert_eq!(p.lever, q.lever, "lever, {case}");
    assert_eq!(p.state, q.state, "pair state, {case}");
    assert_eq!(p.gap, q.gap, "gap, {case}");
    assert_eq!(p.active, q.active, "active, {case}");
    assert_eq!(p.dphi, q.dphi, "dphi, {case}");
    assert_eq!(a.automata.pos, b.automata.pos, "pos, {case}");
    assert_eq!(a.automata.vel, b.automata.vel, "vel, {case}");
    assert_eq!(a.automata.angvel, b.automata.angvel, "angvel, {case}");
    assert_eq!(a.automata.state, b.automata.state, "plastic state, {case}");
    assert_eq!(a.energy, b.energy, "energy, {case}");
}

/// The pair kinematics, the normal update and the plastic re-split four pairs at a time
/// (AVX2, where the processor has it) give the same bits as the one-pair loops: forces,
/// shear, couples, normals, distances, plastic states and motion, elastic and yielding,
/// with a chunk tail that is not a multiple of four.
#[test]
fn pair_passes_in_lanes_are_bit_identical() {
    for (n, plastic) in [(18, false), (18, true), (7, true)] {
        let a = stepped_lanes(
            n,
            1,
            plastic,
            Never,
            Lanes::Wide,
            MeanStressScheme::default(),
        );
        let b = stepped_lanes(
            n,
            1,
            plastic,
            Never,
            Lanes::One,
            MeanStressScheme::default(),
        );
        let yielded = a.automata.state.iter().filter(|&&x| x > 0.0).count();
        assert_eq!(plastic, yielded > 0, "{yielded} yielded");
        // Re-splits from the elastic update's values and from a re-split's.
        let passes = a.timers.max_plastic_passes;
        assert!(!plastic || passes >= 2, "{passes} corrector passes at most");
        assert!(a.pairs.len() % 4 != 0 || n == 18, "{} pairs", a.pairs.len());
        assert!(a.pairs.tau.iter().any(|t| t.norm() > 0.0));
        assert!(a.pairs.couple.iter().any(|t| t.norm() > 0.0));
        assert_same_bits(&a, &b, &format!("n = {n}, plastic = {plastic}"));
    }
}

/// The four-pair normal update and re-split of a scene of a single material, which take
/// its constants without a lookup per end, give the one-pair loops' bits too; on a block
/// without jitter, whose groups of four pairs mostly share a class (one broadcast per
/// constant) and partly do not.
#[test]
fn pair_passes_in_lanes_are_bit_identical_with_one_material() {
    let one_material = |e| Toy {
        e,
        plastic: true,
        materials: 1,
    };
    let scheme = MeanStressScheme::default();
    // Every seventh pair with a larger face: a class of its own in the groups of four.
    let lattice = || {
        let mut packing = crate::test_packings::cubic(7, 1e-3, || 0.0);
        for g in packing.pairs.iter_mut().step_by(7) {
            g.area *= 1.1;
        }
        packing
    };
    let a = stepped_toy(lattice(), 1, one_material, Never, Lanes::Wide, scheme);
    let b = stepped_toy(lattice(), 1, one_material, Never, Lanes::One, scheme);
    assert_eq!(a.consts.len(), 1);
    let classes = a.pairs.classes.rows().len();
    assert_eq!(classes, 2);
    assert!(a.timers.max_plastic_passes >= 2, "the re-split ran");
    assert_same_bits(&a, &b, "one material");
}

/// A plastic toy solver on `packing`, its automata moving and spinning at random (from
/// `seed`), slowly enough that only the weak materials yield; `skip` sets whether its
/// corrector passes skip the chunks outside the plastic zone.
fn moving_toy(packing: &Packing<D3>, skip: bool, seed: u64) -> Solver<D3, Toy> {
    let e = IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap();
    let cfg = SolverConfig::new(StressMode::ThreeD, 5e-8);
    let toy = Toy {
        e,
        plastic: true,
        materials: 3,
    };
    let mut s: Solver<D3, Toy> = Solver::new(packing, toy, Never, cfg).unwrap();
    s.plastic_work.skip_cold = skip;
    let mut rnd = uniform(seed);
    for a in 0..s.automata.len() {
        s.automata.vel[a] = D3::vector(&[rnd(), rnd(), rnd()]) * 0.01;
        s.automata.angvel[a] = D3::vector(&[rnd(), rnd(), rnd()]) * 10.0;
    }
    s
}

/// A corrector pass that skips the chunks outside the plastic zone changes nothing: a
/// block that yields only in a patch of material 1 (slowly moving, so the rest stays
/// elastic) gives the same bits with and without the skip, on one and two threads.
#[test]
fn skipping_the_chunks_outside_the_plastic_zone_changes_nothing() {
    let run = |skip: bool, threads: usize| {
        let mut packing = block(18, 1e-3);
        // Part of the sixth layer in `z`, at the end of the first chunk of automata, so
        // that automata of the second chunk have a pair to it (only as its `j` end).
        let corner =
            |p: &<D3 as Dim>::Vector| p.x < 5.5e-3 && p.y > 6.5e-3 && (p.z - 5e-3).abs() < 0.5e-3;
        for (m, p) in packing.materials.iter_mut().zip(&packing.positions) {
            *m = u16::from(corner(p));
        }
        let mut s = moving_toy(&packing, skip, 99);
        run_on(threads, &mut s, 30);
        s
    };
    let plain = run(false, 1);
    let zone: Vec<bool> = plain.automata.state.iter().map(|&x| x > 0.0).collect();
    let yielded = zone.iter().filter(|&&z| z).count();
    let outside = zone
        .iter()
        .zip(&plain.automata.material)
        .filter(|(&z, &m)| z && m != 1)
        .count();
    assert!(
        yielded > 0 && outside == 0,
        "{yielded} yielded, {outside} outside the patch"
    );
    assert!(plain.timers.max_plastic_passes >= 2);
    for threads in [1, 2] {
        let skipped = run(true, threads);
        // Some but not all chunks were skipped: of pairs by the last re-split, and of
        // automata by the last gather (which also limits the next passes' split
        // records and mixing to its chunks).
        let zone = &skipped.plastic_work.zone;
        for (flags, what) in [(&zone.hot, "pairs"), (&zone.ends, "automata")] {
            let cold = flags.iter().filter(|&&h| !h).count();
            assert!(
                cold > 0 && cold < flags.len(),
                "{cold} of {} chunks of {what} cold",
                flags.len()
            );
        }
        assert_same_bits(&plain, &skipped, &format!("skip, {threads} threads"));
    }
}

/// The same when the zone reaches new chunks in a later step: a second patch, of
/// material 2, in the last chunk of automata starts yielding steps after the first, so
/// the chunks that the last step's gathers marked do not hold it.
#[test]
fn a_zone_that_reaches_new_chunks_gives_the_same_bits() {
    let run = |skip: bool| {
        let mut packing = block(18, 1e-3);
        let n = packing.len();
        for (a, m) in packing.materials.iter_mut().enumerate() {
            *m = if a < 40 {
                1
            } else if a >= n - 40 {
                2
            } else {
                0
            };
        }
        let mut s = moving_toy(&packing, skip, 7);
        // The step in which each patch first yields.
        let mut first = [None, None];
        for step in 0..40 {
            run_on(1, &mut s, 1);
            for (patch, id) in [(0, 1), (1, 2)] {
                let yielded =
                    (0..n).any(|a| s.automata.material[a] == id && s.automata.state[a] > 0.0);
                if yielded && first[patch].is_none() {
                    first[patch] = Some(step);
                }
            }
        }
        (s, first)
    };
    let (plain, first) = run(false);
    let (skipped, _) = run(true);
    let [Some(a), Some(b)] = first else {
        panic!("both patches yield: {first:?}");
    };
    assert!(a < b, "the second patch yields later: steps {a} and {b}");
    assert_same_bits(&plain, &skipped, "a zone that grows");
}

/// The same with switching: unlinked pairs, their gaps and the broken set agree too.
#[test]
fn pair_passes_in_lanes_are_bit_identical_with_switching() {
    let scheme = MeanStressScheme::default();
    let a = stepped_lanes(18, 1, false, Stretch(8e-6), Lanes::Wide, scheme);
    let b = stepped_lanes(18, 1, false, Stretch(8e-6), Lanes::One, scheme);
    let broken = a.pairs.state.iter().filter(|&&x| x != 0).count();
    assert!(broken > 0 && broken < a.pairs.len(), "{broken} broken");
    assert!(a.pairs.gap.iter().any(|&g| g > 0.0), "no open gap");
    assert_same_bits(&a, &b, "switching");
}

/// A jittered square block of `nx` x `ny` automata in plane strain, with random initial
/// velocities and spins, after 30 steps on `threads` threads, the pair passes run as
/// `lanes` says.
fn stepped_2d(
    nx: usize,
    ny: usize,
    threads: usize,
    plastic: bool,
    lanes: Lanes,
) -> Solver<D2, Toy> {
    let d = 1e-3;
    let mut packing = crate::test_packings::square(nx, ny, d, 0.5);
    let mut rnd = uniform(4321);
    for p in &mut packing.positions {
        *p += D2::vector(&[rnd(), rnd()]) * (0.04 * d);
    }
    let e = IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap();
    let cfg = SolverConfig::new(StressMode::PlaneStrain, 5e-8);
    let mut s: Solver<D2, Toy> = Solver::new(
        &packing,
        Toy {
            e,
            plastic,
            materials: 3,
        },
        Never,
        cfg,
    )
    .unwrap();
    lanes.set(&mut s);
    for a in 0..s.automata.len() {
        s.automata.vel[a] = D2::vector(&[rnd(), rnd()]) * 0.1;
        s.automata.angvel[a] = rnd() * 100.0;
    }
    run_on(threads, &mut s, 30);
    s
}

/// The 2D pair passes four pairs at a time (kinematics, normal update and plastic
/// re-split) give the same bits as the one-pair loop, elastic and yielding, over two
/// chunks of pairs with a tail that is not a multiple of four; and two threads give the
/// bits of one.
#[test]
fn pair_passes_in_lanes_are_bit_identical_in_2d() {
    for plastic in [false, true] {
        let a = stepped_2d(40, 30, 1, plastic, Lanes::Wide);
        let b = stepped_2d(40, 30, 1, plastic, Lanes::One);
        let c = stepped_2d(40, 30, 2, plastic, Lanes::Wide);
        let yielded = a.automata.state.iter().filter(|&&x| x > 0.0).count();
        assert_eq!(plastic, yielded > 0, "{yielded} yielded");
        // Re-splits from the elastic update's values and from a re-split's.
        let passes = a.timers.max_plastic_passes;
        assert!(!plastic || passes >= 2, "{passes} corrector passes at most");
        assert!(a.pairs.len() > CHUNK && (a.pairs.len() % CHUNK) % 4 != 0);
        assert!(a.pairs.tau.iter().any(|t| t.norm() > 0.0));
        assert!(a.pairs.couple.iter().any(|&m| m != 0.0));
        assert_same_bits(&a, &b, &format!("2D lanes, plastic = {plastic}"));
        assert_same_bits(&a, &c, &format!("2D threads, plastic = {plastic}"));
    }
}

/// The AVX-512VL build of the four-pair kernels gives the bits of the AVX2 build: 3D
/// elastic, yielding and with switching, and 2D elastic and yielding. (On a processor
/// without AVX-512VL both runs take the AVX2 build and the test checks nothing new.)
#[test]
fn wide_build_of_the_pair_passes_gives_the_avx2_bits() {
    let scheme = MeanStressScheme::default();
    for plastic in [false, true] {
        let a = stepped_lanes(18, 1, plastic, Never, Lanes::Wide, scheme);
        let b = stepped_lanes(18, 1, plastic, Never, Lanes::Avx2, scheme);
        assert_eq!(plastic, a.timers.plastic_steps > 0);
        assert_same_bits(&a, &b, &format!("3D wide, plastic = {plastic}"));
        let a = stepped_2d(40, 30, 1, plastic, Lanes::Wide);
        let b = stepped_2d(40, 30, 1, plastic, Lanes::Avx2);
        assert_same_bits(&a, &b, &format!("2D wide, plastic = {plastic}"));
    }
    let a = stepped_lanes(18, 1, false, Stretch(8e-6), Lanes::Wide, scheme);
    let b = stepped_lanes(18, 1, false, Stretch(8e-6), Lanes::Avx2, scheme);
    assert!(a.pairs.state.iter().any(|&x| x != 0));
    assert_same_bits(&a, &b, "3D wide, switching");
}

/// Without switching, the forces of a plastic step are gathered with the trial stresses
/// and again only where the return re-split a pair: they equal a fresh gather of the
/// final pair state, bit for bit, with some automata yielding and some not.
#[test]
fn forces_of_a_partly_yielding_step_are_those_of_a_fresh_gather() {
    let mut s = stepped(12, 1, true, Never);
    let mut checked = 0;
    for _ in 0..10 {
        s.advance().unwrap();
        let affected = s.plastic_work.affected.iter().filter(|&&a| a).count();
        if s.last_plastic_passes == 0 || affected == s.automata.len() {
            continue;
        }
        let (force, torque) = (s.automata.force.clone(), s.automata.torque.clone());
        s.gather_forces();
        assert_eq!(force, s.automata.force, "forces");
        assert_eq!(torque, s.automata.torque, "torques");
        checked += 1;
    }
    assert!(checked > 0, "no step yielded in part");
}

/// The forces, torques, average stresses and pivots scattered from the pairs are the
/// bits of the gather through the incidence, on one to three threads: on a stepped 3D
/// block (all pairs alike), with some pairs transmitting no force, with the pairs
/// reversed and in a random order (so that the tasks' incoming pairs are spread over the
/// whole list), and on a 2D block.
#[test]
fn scattered_forces_are_the_gather_bits_on_any_thread_count() {
    fn check<D: Dim, S: SwitchingCriterion<D>>(s: &mut Solver<D, Toy, S>, what: &str) {
        // The number of automata whose entries differ (a dump of the arrays is no help).
        fn differ<T: PartialEq>(a: &[T], b: &[T]) -> usize {
            a.iter().zip(b).filter(|(x, y)| x != y).count() + a.len().abs_diff(b.len())
        }
        s.gather();
        let au = &s.automata;
        let (force, torque) = (au.force.clone(), au.torque.clone());
        let (stress, pivot) = (au.stress.clone(), au.pivot.clone());
        assert!(force.iter().any(|f| f.norm() > 0.0), "{what}: no force");
        assert!(pivot.iter().any(|&p| p != 0.0), "{what}: no stress");
        let clear = |s: &mut Solver<D, Toy, S>| {
            let au = &mut s.automata;
            au.force.iter_mut().for_each(|f| *f = D::Vector::zero());
            au.stress.iter_mut().for_each(|x| *x = D::Sym::default());
            au.pivot.iter_mut().for_each(|p| *p = 0.0);
        };
        // Starting on the thread count the last check ended on, so that a plan kept from
        // a changed incidence would be used.
        for threads in [3, 1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let on = format!("{what}, {threads} threads");
            let mut diffs = Vec::new();
            clear(s);
            pool.install(|| s.scatter_forces());
            let au = &s.automata;
            diffs.push(("forces", differ(&force, &au.force)));
            diffs.push(("torques", differ(&torque, &au.torque)));
            clear(s);
            pool.install(|| s.scatter_stress());
            let au = &s.automata;
            diffs.push(("stresses", differ(&stress, &au.stress)));
            diffs.push(("pivots", differ(&pivot, &au.pivot)));
            clear(s);
            pool.install(|| s.scatter_all());
            let au = &s.automata;
            diffs.push(("forces with stresses", differ(&force, &au.force)));
            diffs.push(("torques with stresses", differ(&torque, &au.torque)));
            diffs.push(("stresses with forces", differ(&stress, &au.stress)));
            diffs.push(("pivots with forces", differ(&pivot, &au.pivot)));
            for (name, n) in diffs {
                assert_eq!(
                    n, 0,
                    "{on}: {name} of {n} automata differ from the gather's"
                );
            }
        }
    }
    fn permute<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
        *v = order.iter().map(|&k| v[k]).collect();
    }
    // More than two blocks of automata, so two and three tasks have boundaries.
    let mut s = stepped(18, 1, false, Never);
    assert!(s.automata.len() > 2 * super::scatter::BLOCK);
    check(&mut s, "3D");
    for k in (0..s.pairs.len()).step_by(7) {
        s.pairs.active[k] = false;
    }
    check(&mut s, "3D, some pairs without force");
    let reorder = |s: &mut Solver<D3, Toy, Never>, order: &[usize]| {
        let p = &mut s.pairs;
        permute(&mut p.ij, order);
        permute(&mut p.class, order);
        permute(&mut p.normal, order);
        permute(&mut p.sigma, order);
        permute(&mut p.tau, order);
        permute(&mut p.couple, order);
        permute(&mut p.lever, order);
        permute(&mut p.dist, order);
        permute(&mut p.active, order);
        s.incidence = Incidence::new(s.automata.len(), &s.pairs.ij);
    };
    // Reversed, each automaton's pairs as the first end come just before a pair that has
    // it as the second end, also across the tasks' boundaries.
    let reversed: Vec<usize> = (0..s.pairs.len()).rev().collect();
    reorder(&mut s, &reversed);
    check(&mut s, "3D, pairs in reverse order");
    let mut rnd = uniform(7);
    let mut order: Vec<usize> = (0..s.pairs.len()).collect();
    for k in (1..order.len()).rev() {
        let r = ((rnd() + 0.5) * (k + 1) as Real) as usize;
        order.swap(k, r.min(k));
    }
    reorder(&mut s, &order);
    check(&mut s, "3D, pairs in random order");
    let mut s = stepped_2d(80, 60, 1, false, Lanes::Wide);
    check(&mut s, "2D");
}
