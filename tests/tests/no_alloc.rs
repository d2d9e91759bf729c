//! The time-step loop allocates nothing on the heap (issue: no allocation per step).
//!
//! A counting global allocator records allocations made by any thread; after
//! the first steps (which may size scratch buffers), further steps of an elastic and an
//! elastic-plastic specimen with a load-unload boundary condition must allocate zero
//! times, in 3D and 2D, on specimens large enough to be split into several parallel
//! chunks. (The plastic corrector's list of start-of-step values holds the pairs near
//! yielding automata only; it grows geometrically while the plastic zone grows, so a
//! whole run reallocates it at most `log2(pairs)` times.)

use mca_core::material::{IsotropicElastic, StressMode};
use mca_core::math::{Dim, D2, D3};
use mca_core::response::ResponseFunction;
use mca_core::solver::{Friction, Profile, RigidBody, RigidShape, Solver};
use mca_core::switching::Never;
use mca_lattice::{Fcc, Hexagonal, Shape, SpecimenBuilder};
use mca_models::plastic::{HardeningSlope, LinearHardening, VonMisesWilkins};
use mca_models::LinearElastic;
use mca_tests::pulled_bar as bar;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;

/// Allocations by every thread of the process (the stepping thread and the workers of
/// the parallel passes).
static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.load(Ordering::Relaxed)
}

fn aluminium() -> IsotropicElastic {
    IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap()
}

fn steps_allocate<D: Dim, R: ResponseFunction<D>>(s: &mut Solver<D, R, Never>) -> u64 {
    // Stepping from a worker of the pool, as `mca run` does: rayon's queue for jobs
    // injected from outside a pool allocates a block every few dozen injections.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    pool.install(|| {
        s.run(20).unwrap();
        // The counter sees allocations (one test function, so nothing else runs).
        let probe = allocations();
        std::hint::black_box(Vec::<u64>::with_capacity(16));
        assert_eq!(
            allocations(),
            probe + 1,
            "the allocation counter does not count"
        );
        // Up to three windows of 200 steps; the fewest allocations of a window count.
        // Rayon's work-stealing deques can grow when a worker is descheduled on a loaded
        // machine (seen once: 2 allocations in 200 steps), which is the scheduler's, not
        // the step's; an allocation made by every step (or every few steps) shows in
        // every window.
        let mut counts = Vec::with_capacity(3);
        for _ in 0..3 {
            let before = allocations();
            s.run(200).unwrap();
            let n = allocations() - before;
            counts.push(n);
            if n == 0 {
                break;
            }
        }
        if counts.len() > 1 {
            eprintln!("allocations per window of 200 steps: {counts:?}");
        }
        counts.iter().copied().min().unwrap_or(0)
    })
}

/// One test function: the counter is process-wide, so no other test may run beside it.
#[test]
fn steps_do_not_allocate() {
    steps_do_not_allocate_3d();
    steps_do_not_allocate_2d();
}

fn steps_do_not_allocate_3d() {
    let fcc = Fcc::new(1e-3).unwrap();
    let packing = SpecimenBuilder::<D3>::new(
        &fcc,
        Shape::cuboid([0.0, 0.0, 0.0].into(), [16e-3, 20e-3, 16e-3].into()),
    )
    .build()
    .unwrap();
    assert!(
        packing.len() > 3 * 2048,
        "{} automata: one parallel chunk",
        packing.len()
    );
    let mut elastic = bar(
        &packing,
        LinearElastic::single(aluminium()),
        StressMode::ThreeD,
    );
    assert_eq!(steps_allocate(&mut elastic), 0, "elastic 3D steps allocate");
    let h = LinearHardening::new(50e6, HardeningSlope::Plastic(10e9), &aluminium()).unwrap();
    let plastic = VonMisesWilkins::single(aluminium(), h).unwrap();
    let mut plastic = bar(&packing, plastic, StressMode::ThreeD);
    assert_eq!(
        steps_allocate(&mut plastic),
        0,
        "elastic-plastic 3D steps allocate"
    );
    // The plastic run did yield, so the correction path was exercised.
    assert!(plastic.automata.state.iter().any(|s| s.eps_p > 0.0));
}

fn steps_do_not_allocate_2d() {
    let hex = Hexagonal::new(1e-3, 1e-3).unwrap();
    let packing = SpecimenBuilder::<D2>::new(
        &hex,
        Shape::cuboid([0.0, 0.0].into(), [60e-3, 60e-3].into()),
    )
    .build()
    .unwrap();
    let mut s = bar(
        &packing,
        LinearElastic::single(aluminium()),
        StressMode::PlaneStrain,
    );
    assert_eq!(steps_allocate(&mut s), 0, "elastic 2D steps allocate");
    // With rigid bodies: a frictional disc pressed into one side, a wall at the other.
    let mut s = bar(
        &packing,
        LinearElastic::single(aluminium()),
        StressMode::PlaneStrain,
    );
    let xs = || packing.positions.iter().map(|p| D2::component(p, 0));
    let (xmin, xmax) = (xs().fold(f64::MAX, f64::min), xs().fold(f64::MIN, f64::max));
    let friction = Friction::new(0.5, 0.4).unwrap();
    let still = vec![Profile::Constant(0.0), Profile::Constant(0.0)];
    let disc = RigidShape::sphere(D2::vector(&[xmax + 10.49e-3, 30e-3]), 10e-3).unwrap();
    let wall = RigidShape::plane(D2::vector(&[xmin - 0.5e-3, 0.0]), D2::vector(&[1.0, 0.0]));
    let wall = wall.unwrap();
    let moving = vec![Profile::Constant(-1.0), Profile::Constant(0.5)];
    s.add_rigid_body(RigidBody::new("disc", disc, moving, friction))
        .unwrap();
    s.add_rigid_body(RigidBody::new("wall", wall, still, friction))
        .unwrap();
    assert_eq!(
        steps_allocate(&mut s),
        0,
        "2D steps with rigid bodies allocate"
    );
    assert!(s.rigid.bodies[0].contacts > 0);
}
