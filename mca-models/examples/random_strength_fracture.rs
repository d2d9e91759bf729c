//! A user-defined switching criterion through the trait: a heterogeneous brittle solid
//! whose automata carry random tensile strengths.
//!
//! A linked pair breaks when its normal specific force reaches the weaker of its two
//! automata's strengths, `sigma_p >= min(s_i, s_j)` (Pa, tension positive). A chain of
//! automata pulled quasi-statically carries the same normal force in every pair, so
//! its peak stress is the smallest strength of the chain and the pair that breaks
//! touches the weakest automaton. Run:
//! `cargo run -p mca-models --example random_strength_fracture`.

use mca_core::material::{IsotropicElastic, StressMode};
use mca_core::math::{Dim, Real, D2};
use mca_core::packing::{Packing, PairGeometry};
use mca_core::solver::{pair_state, Damping, Profile, Solver, SolverConfig, VelocityBc};
use mca_core::switching::{PairView, SwitchingCriterion};
use mca_models::LinearElastic;

/// Per-automaton tensile strengths, Pa.
struct RandomStrength {
    strength: Vec<Real>,
}

impl RandomStrength {
    /// Strengths uniform in `[lo, hi]` Pa for `n` automata, from a fixed seed.
    fn uniform(n: usize, lo: Real, hi: Real, mut seed: u64) -> Self {
        let strength = (0..n)
            .map(|_| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                lo + (hi - lo) * ((seed >> 11) as Real / (1u64 << 53) as Real)
            })
            .collect();
        RandomStrength { strength }
    }
}

impl<D: Dim> SwitchingCriterion<D> for RandomStrength {
    fn breaks(&self, pair: &PairView<'_, D>) -> bool {
        let [i, j] = pair.ij;
        pair.sigma >= self.strength[i].min(self.strength[j])
    }
}

const D: Real = 1e-3;

/// A vertical chain of `n` square automata of size `D`, unit thickness.
fn chain(n: usize) -> Packing<D2> {
    let positions: Vec<_> = (0..n).map(|k| D2::vector(&[0.0, k as Real * D])).collect();
    let pairs = (0..n - 1)
        .map(|k| PairGeometry {
            i: k as u32,
            j: k as u32 + 1,
            area: D,
            q0: [0.5 * D, 0.5 * D],
            face_inertia: D * D * D / 12.0,
            face_polar: 0.0,
        })
        .collect();
    Packing {
        lattice: "square".into(),
        spacing: D,
        thickness: 1.0,
        volumes: vec![D * D; n],
        materials: vec![0; n],
        positions,
        pairs,
    }
}

/// Pulls the chain until a pair breaks; returns the peak stress (top reaction over
/// the face area, Pa), the broken pair and the strengths.
fn pull(n: usize) -> (Real, usize, Vec<Real>) {
    let material = IsotropicElastic::new(70e9, 0.3, 2700.0).unwrap();
    let criterion = RandomStrength::uniform(n, 40e6, 60e6, 0x2545f4914f6cdd1d);
    let strengths = criterion.strength.clone();
    let dt = 0.3 * D / material.split(StressMode::PlaneStress).p_wave;
    let mut cfg = SolverConfig::new(StressMode::PlaneStress, dt);
    cfg.damping = Damping {
        local: 0.5,
        viscous: 0.0,
    };
    let response = LinearElastic::new(vec![material]).unwrap();
    let mut s = Solver::new(&chain(n), response, criterion, cfg).unwrap();
    let v = 0.1;
    let ramp = 4e-5;
    let end = |name: &str, a: u32, vy: Profile| VelocityBc {
        name: name.into(),
        group: vec![a],
        components: vec![Some(Profile::Constant(0.0)), Some(vy)],
        fix_rotation: true,
    };
    s.add_velocity_bc(end("bottom", 0, Profile::Constant(0.0)))
        .unwrap();
    s.add_velocity_bc(end(
        "top",
        n as u32 - 1,
        Profile::Table(vec![[0.0, 0.0], [ramp, v]]),
    ))
    .unwrap();
    let mut peak: Real = 0.0;
    for _ in 0..200_000 {
        s.advance().unwrap();
        peak = peak.max(D2::component(&s.reactions[1], 1) / D);
        if s.broken_pairs() > 0 {
            break;
        }
    }
    let broken = (0..s.pairs.len())
        .find(|&k| s.pairs.state[k] != pair_state::LINKED)
        .expect("a pair broke");
    (peak, broken, strengths)
}

fn main() {
    let (peak, broken, strengths) = pull(24);
    let weakest = strengths.iter().cloned().fold(Real::INFINITY, Real::min);
    println!(
        "peak {:.3} MPa, weakest automaton {:.3} MPa, broken pair {broken}",
        peak / 1e6,
        weakest / 1e6
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The peak stress of the chain is its weakest strength (1 %), and the broken
    /// pair touches the weakest automaton.
    #[test]
    fn chain_breaks_at_its_weakest_automaton() {
        let (peak, broken, strengths) = pull(24);
        let (k_min, weakest) =
            strengths
                .iter()
                .cloned()
                .enumerate()
                .fold(
                    (0, Real::INFINITY),
                    |a, (k, s)| if s < a.1 { (k, s) } else { a },
                );
        assert!(
            (peak - weakest).abs() <= 1e-2 * weakest,
            "peak {peak} Pa vs {weakest} Pa"
        );
        assert!(
            broken == k_min || broken + 1 == k_min,
            "pair {broken}, weakest {k_min}"
        );
    }
}
