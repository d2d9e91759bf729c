//! One output frame: the per-automaton (and per-pair) fields of the solver at a
//! step, copied out in 3D form (2D vectors get `z = 0`, 2D tensors `xz = yz = 0`).
//!
//! A frame is captured between steps; its buffers are allocated here, at frame time,
//! never inside the step loop.

use mca_core::math::{Dim, Real, SymTensor, VectorSpace};
use mca_core::response::ResponseFunction;
use mca_core::solver::{pair_state, Solver};
use mca_core::switching::SwitchingCriterion;

/// The fields of one frame.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    /// Step number.
    pub step: u64,
    /// Simulated time, s.
    pub time: Real,
    /// Automaton radius for glyphs (half the automaton size), m.
    pub radius: Real,
    /// Positions, m.
    pub pos: Vec<[Real; 3]>,
    /// Displacements from the reference positions, m.
    pub displacement: Vec<[Real; 3]>,
    /// Velocities, m/s.
    pub velocity: Vec<[Real; 3]>,
    /// Average stress `[xx, yy, zz, xy, yz, xz]`, Pa.
    pub stress: Vec<[Real; 6]>,
    /// Mean stress `tr / 3` (tension positive), Pa.
    pub mean_stress: Vec<Real>,
    /// Von Mises equivalent stress, Pa.
    pub von_mises: Vec<Real>,
    /// Equivalent plastic strain.
    pub plastic_strain: Vec<Real>,
    /// Broken pairs of each automaton.
    pub damage: Vec<u32>,
    /// Material ids.
    pub material: Vec<u16>,
    /// Pairs `[i, j]` of owned automata, every state (only when pairs were asked for).
    pub links: Vec<[u32; 2]>,
    /// State of each pair: 0 linked, 1 unlinked (open, or closed and sticking),
    /// 2 unlinked and sliding ([`pair_state`]).
    pub link_state: Vec<u8>,
    /// Normal specific force of each pair (tension positive), Pa.
    pub link_normal: Vec<Real>,
    /// Normal force `sigma S` of each pair (tension positive), N.
    pub link_force: Vec<Real>,
    /// Magnitude of the tangential specific force of each pair, Pa.
    pub link_shear: Vec<Real>,
    /// Relative length change `(r - r0) / r0` of each pair.
    pub link_strain: Vec<Real>,
    /// Gap of each pair, m: `> 0` for an open unlinked pair, 0 otherwise.
    pub link_gap: Vec<Real>,
}

fn to3<V: VectorSpace>(v: &V) -> [Real; 3] {
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate().take(V::len()) {
        *o = v.get(k);
    }
    out
}

impl Frame {
    /// Copies the owned automata of `solver` (and its pairs when `pairs`).
    pub fn capture<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>>(
        solver: &Solver<D, R, S>,
        spacing: Real,
        pairs: bool,
    ) -> Self {
        let a = &solver.automata;
        let n = a.owned;
        let mut f = Frame {
            step: solver.step,
            time: solver.time,
            radius: 0.5 * spacing,
            ..Default::default()
        };
        f.pos = a.pos[..n].iter().map(to3).collect();
        f.displacement = (0..n).map(|i| to3(&(a.pos[i] - a.ref_pos[i]))).collect();
        f.velocity = a.vel[..n].iter().map(to3).collect();
        let stress = solver.stresses();
        f.stress = stress[..n].iter().map(|s| s.to_sym3().c).collect();
        f.mean_stress = stress[..n].iter().map(|s| s.mean()).collect();
        f.von_mises = stress[..n].iter().map(|s| s.von_mises()).collect();
        f.plastic_strain = a.state[..n].iter().map(R::plastic_strain).collect();
        f.damage = (0..n).map(|i| a.broken_of(i)).collect();
        f.material = a.material[..n].to_vec();
        if pairs {
            let p = &solver.pairs;
            for k in 0..p.len() {
                let [i, j] = p.ij[k];
                if i as usize >= n || j as usize >= n {
                    continue;
                }
                let state = p.state[k];
                f.links.push([i, j]);
                f.link_state.push(state);
                f.link_normal.push(p.sigma[k]);
                f.link_force.push(p.sigma[k] * p.constants(k).area);
                f.link_shear.push(p.tau[k].norm());
                let r0 = p.reference_distance(k, &solver.automata.ref_pos);
                f.link_strain.push((p.dist[k] - r0) / r0);
                let open = state != pair_state::LINKED && !p.active[k];
                f.link_gap.push(if open { p.gap[k].max(0.0) } else { 0.0 });
            }
        }
        f
    }

    /// Number of automata.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
}
