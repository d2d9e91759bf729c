//! Formulation 11, item 12: renumbering automata and reordering pairs changes the
//! results by round-off only.
//!
//! The same random specimen and initial state are run twice, once with the automata
//! and pairs in the lattice generator's order and once randomly permuted (pairs
//! re-oriented to keep `i < j`, with their lever arms swapped). Every per-automaton
//! and per-pair update depends on its own and its neighbours' data only, and the
//! pivot sweeps are Jacobi sweeps, so the order enters only through the order of the
//! floating-point sums of each automaton's pair terms.

use crate::support::*;
use mca_core::material::StressMode;
use mca_core::math::{Dim, Real, SymTensor, VectorSpace};
use mca_core::packing::Packing;
use mca_core::solver::MeanStressScheme;

/// Steps per case.
const STEPS: u64 = 150;

/// Tolerance on the largest position difference relative to the largest displacement,
/// and on velocities relative to the largest speed: round-off of the sums (each a few
/// `eps` per step) grows at most linearly in a linear conservative system, plus the
/// pivot solve's tolerance (1e-12) -- measured below 1e-12.
const TOL: Real = 1e-9;

/// The packing renumbered by `perm` (new index of automaton `a` is `perm[a]`) with the
/// pairs in the order `order`.
fn permuted<D: Dim>(p: &Packing<D>, perm: &[usize], order: &[usize]) -> Packing<D> {
    let n = p.len();
    let mut q = p.clone();
    for a in 0..n {
        q.positions[perm[a]] = p.positions[a];
        q.volumes[perm[a]] = p.volumes[a];
        q.materials[perm[a]] = p.materials[a];
    }
    q.pairs = order
        .iter()
        .map(|&k| {
            let mut g = p.pairs[k];
            let (i, j) = (perm[g.i as usize] as u32, perm[g.j as usize] as u32);
            if i < j {
                g.i = i;
                g.j = j;
            } else {
                g.i = j;
                g.j = i;
                g.q0 = [g.q0[1], g.q0[0]];
            }
            g
        })
        .collect();
    q
}

/// Fisher-Yates shuffle of `0..n`.
fn shuffle(rng: &mut Rng, n: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
    v
}

fn check_permutation<D: Setup>(case: &Case, mode: StressMode) -> TestResult {
    let scene = Scene::<D>::new(case, mode);
    let mut cfg = scene.config();
    cfg.mean_stress = MeanStressScheme::Converged {
        tol: 1e-12,
        max_sweeps: 2000,
    };
    let mut a = scene.elastic(cfg);
    let mut rng = Rng::new(case.seed);
    Motion::typical(&scene, STEPS).apply(&mut a, &mut rng);
    let n = a.automata.owned;
    let perm = shuffle(&mut rng, n);
    let order = shuffle(&mut rng, scene.packing.pairs.len());
    let mut b = scene.elastic_on(&permuted(&scene.packing, &perm, &order), cfg);
    for i in 0..n {
        b.automata.vel[perm[i]] = a.automata.vel[i];
        b.automata.angvel[perm[i]] = a.automata.angvel[i];
    }
    for _ in 0..STEPS {
        advance(&mut a)?;
        advance(&mut b)?;
    }
    let (mut du, mut dx, mut vmax, mut dv): (Real, Real, Real, Real) = (0.0, 0.0, 0.0, 0.0);
    let (mut smax, mut ds): (Real, Real) = (0.0, 0.0);
    for i in 0..n {
        let k = perm[i];
        du = du.max((a.automata.pos[i] - a.automata.ref_pos[i]).norm());
        dx = dx.max((a.automata.pos[i] - b.automata.pos[k]).norm());
        vmax = vmax.max(a.automata.vel[i].norm());
        dv = dv.max((a.automata.vel[i] - b.automata.vel[k]).norm());
        smax = smax.max(a.stress_of(i).norm());
        ds = ds.max((a.stress_of(i) - b.stress_of(k)).norm());
    }
    let (ex, ev, es) = (dx / du, dv / vmax, ds / smax);
    report("permutation: position", ex);
    report("permutation: velocity", ev);
    report("permutation: stress", es);
    prop_assert!(
        ex <= TOL && ev <= TOL && es <= TOL,
        "renumbered run differs: positions {ex:e}, velocities {ev:e}, stresses {es:e}"
    );
    Ok(())
}

invariant!(permutation, check_permutation, 8);
