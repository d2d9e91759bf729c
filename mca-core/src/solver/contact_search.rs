//! New contacts between automata that are not pairs yet (formulation 9.2): crack faces
//! meeting, fragments colliding, a specimen pressed against another body.
//!
//! A Verlet list with a skin, built with a cell list. At a build every two automata
//! closer than their contact distance `r_c` plus the skin `delta` that are not a pair yet
//! become an unlinked pair with an open gap `r - r_c`; the contact law (formulation 9.1)
//! then closes it when the gap reaches zero. The list is rebuilt only when some automaton
//! has moved more than `delta / 2` since the last build (checked every step in one pass
//! over the positions, no allocation): until then no two automata outside the list can
//! have approached each other by more than `delta`, so none can touch.
//!
//! Geometry of a new pair (the reference distances and face area the packing gives
//! every automaton):
//!
//! * automaton size `d_i = 2 mean(q0_i)` over its packing pairs (the lattice spacing on
//!   any consistent lattice), contact distance `r_c = (d_i + d_j) / 2`;
//! * lever arms `q0 = [d_i / 2, d_j / 2]`, so `q0_i + q0_j = r_c` and the pair
//!   compliance `C = q0_i / 2G_i + q0_j / 2G_j` is the one of a lattice pair;
//! * face area `S = min(S_i, S_j)` with `S_i` the mean face area of automaton `i`'s
//!   packing pairs (the lattice face area);
//! * no couples (unlinked pairs carry none).
//!
//! Two faces of the same lattice meeting again (a crack closing, or two blocks cut from
//! one lattice pressed together) thus get the distance, area and stiffness of the
//! lattice pairs they replace: a new contact behaves like a closed crack face.
//! Automata without packing pairs take the means over all pairs (or the packing
//! spacing and `Omega / d`).
//!
//! The search runs only with an active switching criterion (the contact law exists
//! only then) and when [`NewContacts::enabled`]. Builds may allocate (they grow the
//! pair arrays and rebuild the incidence); steps between builds do not. Found pairs are
//! sorted by `(i, j)` and appended after the existing ones, so the pair order, and with
//! it every result, is independent of the thread count. At a build, appended pairs that
//! are open and farther apart than `r_c + delta` are dropped again (they are found
//! again when they come back), which bounds the pair list when fragments fly apart.

use super::par::CHUNK;
use super::state::{pair_state, Incidence};
use super::Solver;
use crate::error::{Error, Result};
use crate::math::{bounds, Dim, Real, VectorSpace};
use crate::packing::Packing;
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;
use rayon::prelude::*;

/// Settings of the search for new contacts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewContacts {
    /// Search for new contacts (needs an active switching criterion). Default off.
    pub enabled: bool,
    /// Skin `delta` as a fraction of the largest automaton size (dimensionless, > 0;
    /// default 0.25: rebuilds every `delta / 2v` of approach, and no second
    /// neighbour of a lattice at rest is in range, those being at `sqrt 2 d` or more).
    pub skin: Real,
    /// Drop appended pairs that are open and farther apart than `r_c + delta` at a
    /// build (default on).
    pub drop_far: bool,
}

impl Default for NewContacts {
    fn default() -> Self {
        NewContacts {
            enabled: false,
            skin: 0.25,
            drop_far: true,
        }
    }
}

/// Geometry and state of the search.
#[derive(Clone, Debug)]
pub(super) struct ContactSearch<D: Dim> {
    /// Pairs of the packing: the first pairs of the list, never dropped.
    pub lattice_pairs: usize,
    /// Automaton sizes `d_i`, m.
    size: Vec<Real>,
    /// Mean face areas `S_i`, m^2.
    face: Vec<Real>,
    /// Skin `delta`, m.
    pub skin: Real,
    /// Largest automaton size, m.
    max_size: Real,
    /// Positions at the last build (empty before the first).
    pub build_pos: Vec<D::Vector>,
    /// Builds so far.
    pub builds: u64,
}

impl<D: Dim> ContactSearch<D> {
    /// Sizes and face areas of the automata of `packing`, and the skin (`skin` times
    /// the largest size). With `active == false` nothing is stored.
    pub(super) fn new(packing: &Packing<D>, skin: Real, active: bool) -> Self {
        let n = packing.len();
        let mut s = ContactSearch {
            lattice_pairs: packing.pairs.len(),
            size: Vec::new(),
            face: Vec::new(),
            skin: 0.0,
            max_size: 0.0,
            build_pos: Vec::new(),
            builds: 0,
        };
        if !active {
            return s;
        }
        let mut q = vec![0.0; n];
        let mut area = vec![0.0; n];
        let mut count = vec![0u32; n];
        let (mut q_all, mut s_all) = (0.0, 0.0);
        for g in &packing.pairs {
            for (side, a) in [g.i as usize, g.j as usize].into_iter().enumerate() {
                q[a] += g.q0[side];
                area[a] += g.area;
                count[a] += 1;
            }
            q_all += g.q0[0] + g.q0[1];
            s_all += 2.0 * g.area;
        }
        let m = 2.0 * packing.pairs.len() as Real;
        let (d_mean, s_mean) = if m > 0.0 {
            (2.0 * q_all / m, s_all / m)
        } else {
            (packing.spacing, 0.0)
        };
        for a in 0..n {
            if count[a] > 0 {
                q[a] = 2.0 * q[a] / count[a] as Real;
                area[a] /= count[a] as Real;
            } else {
                q[a] = d_mean;
                area[a] = if s_mean > 0.0 {
                    s_mean
                } else {
                    packing.volumes[a] / d_mean
                };
            }
        }
        s.max_size = q.iter().copied().fold(0.0, Real::max);
        s.skin = skin * s.max_size;
        s.size = q;
        s.face = area;
        s
    }

    /// Heap bytes, bytes.
    pub(super) fn heap_bytes(&self) -> usize {
        (self.size.capacity() + self.face.capacity()) * size_of::<Real>()
            + self.build_pos.capacity() * size_of::<D::Vector>()
    }

    /// Contact distance `r_c` of automata `i` and `j`, m.
    #[inline]
    pub(super) fn contact_distance(&self, i: usize, j: usize) -> Real {
        0.5 * (self.size[i] + self.size[j])
    }
}

/// Checks the settings.
pub(super) fn validate(c: &NewContacts, active: bool) -> Result<()> {
    if !c.enabled {
        return Ok(());
    }
    if !active {
        return Err(Error::Invalid {
            what: "new contacts".into(),
            why: "the search for new contacts needs a switching criterion (the unlinked \
                  contact law is compiled only with one)"
                .into(),
        });
    }
    if !(c.skin.is_finite() && c.skin > 0.0) {
        return Err(Error::Invalid {
            what: "contact skin".into(),
            why: format!("skin = {}; it must be finite and > 0", c.skin),
        });
    }
    Ok(())
}

/// A cell list of points: the points sorted by the linear key of their cell.
struct Cells {
    lo: [Real; 3],
    h: Real,
    dims: [u64; 3],
    /// `(cell key, point)`, sorted.
    sorted: Vec<(u64, u32)>,
}

impl Cells {
    fn new<D: Dim>(pos: &[D::Vector], h: Real) -> Self {
        let (lo_v, hi_v) = bounds::<D>(pos).expect("a packing holds automata");
        let mut lo = [0.0; 3];
        let mut extent: Real = 0.0;
        for (k, l) in lo.iter_mut().enumerate().take(D::N) {
            *l = lo_v.get(k);
            extent = extent.max(hi_v.get(k) - lo_v.get(k));
        }
        // At most 2^20 cells per direction, so keys fit 64 bits in 3D.
        let h = h.max(extent / (1u64 << 20) as Real);
        let mut dims = [1u64; 3];
        for (k, d) in dims.iter_mut().enumerate().take(D::N) {
            *d = ((hi_v.get(k) - lo[k]) / h) as u64 + 1;
        }
        let mut c = Cells {
            lo,
            h,
            dims,
            sorted: Vec::with_capacity(pos.len()),
        };
        for (a, p) in pos.iter().enumerate() {
            let key = c.key(&c.cell::<D>(p));
            c.sorted.push((key, a as u32));
        }
        c.sorted.sort_unstable();
        c
    }

    fn cell<D: Dim>(&self, p: &D::Vector) -> [u64; 3] {
        let mut c = [0u64; 3];
        for (k, ck) in c.iter_mut().enumerate().take(D::N) {
            *ck = (((p.get(k) - self.lo[k]) / self.h) as u64).min(self.dims[k] - 1);
        }
        c
    }

    fn key(&self, c: &[u64; 3]) -> u64 {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }

    /// Points of the cell with key `key`.
    fn points(&self, key: u64) -> &[(u64, u32)] {
        let a = self.sorted.partition_point(|e| e.0 < key);
        let b = self.sorted.partition_point(|e| e.0 <= key);
        &self.sorted[a..b]
    }

    /// Calls `f` with the key of every cell of the `3^N` block around `c`.
    fn around<D: Dim>(&self, c: &[u64; 3], mut f: impl FnMut(u64)) {
        let span = |k: usize| -> (u64, u64) {
            if k >= D::N {
                return (0, 0);
            }
            (c[k].saturating_sub(1), (c[k] + 1).min(self.dims[k] - 1))
        };
        let (x0, x1) = span(0);
        let (y0, y1) = span(1);
        let (z0, z1) = span(2);
        for z in z0..=z1 {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    f(self.key(&[x, y, z]));
                }
            }
        }
    }
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// The per-step hook: rebuilds the contact list when some automaton has moved more
    /// than half the skin since the last build (or at the first step).
    pub(super) fn update_contacts(&mut self) {
        let c = &self.contacts;
        if !c.build_pos.is_empty() {
            let half = 0.5 * c.skin;
            let limit = half * half;
            let pos = &self.automata.pos;
            let moved = pos
                .iter()
                .zip(&c.build_pos)
                .any(|(p, b)| (*p - *b).norm_squared() > limit);
            if !moved {
                return;
            }
        }
        self.rebuild_contacts();
    }

    /// Number of builds of the contact list so far.
    pub fn contact_builds(&self) -> u64 {
        self.contacts.builds
    }

    /// Number of pairs of the packing (the first pairs of the list); pairs after them
    /// are new contacts.
    pub fn lattice_pairs(&self) -> usize {
        self.contacts.lattice_pairs
    }

    /// Skin of the contact search, m (0 without an active switching criterion).
    pub fn contact_skin(&self) -> Real {
        self.contacts.skin
    }

    /// Pairs `[i, j]`, `i < j`, sorted, of automata closer than their contact distance
    /// plus the skin that are not a pair yet (needs an active switching criterion).
    pub fn contact_candidates(&self) -> Vec<[u32; 2]> {
        if !S::ACTIVE {
            return Vec::new();
        }
        let c = &self.contacts;
        let pos = &self.automata.pos;
        let n = pos.len();
        let owned = self.automata.owned;
        let cells = Cells::new::<D>(pos, c.max_size + c.skin);
        let (p, inc) = (&self.pairs, &self.incidence);
        let paired = |i: usize, j: u32| {
            inc.of(i)
                .iter()
                .any(|&e| p.ij[(e >> 1) as usize][1 - (e & 1) as usize] == j)
        };
        let chunks: Vec<Vec<[u32; 2]>> = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|ch| {
                let mut out = Vec::new();
                for i in ch * CHUNK..((ch + 1) * CHUNK).min(n) {
                    let xi = pos[i];
                    let start = out.len();
                    cells.around::<D>(&cells.cell::<D>(&xi), |key| {
                        for &(_, j) in cells.points(key) {
                            let ju = j as usize;
                            if ju <= i || (i >= owned && ju >= owned) {
                                continue;
                            }
                            let reach = c.contact_distance(i, ju) + c.skin;
                            if (pos[ju] - xi).norm_squared() < reach * reach && !paired(i, j) {
                                out.push([i as u32, j]);
                            }
                        }
                    });
                    out[start..].sort_unstable();
                }
                out
            })
            .collect();
        chunks.concat()
    }

    /// Rebuilds the contact list now: drops far open new contacts (with
    /// [`NewContacts::drop_far`]), appends the [`Solver::contact_candidates`] as open
    /// unlinked pairs, rebuilds the incidence and records the positions.
    pub fn rebuild_contacts(&mut self) {
        if !S::ACTIVE {
            return;
        }
        let n = self.automata.len();
        let lattice = self.contacts.lattice_pairs;
        if self.config.new_contacts.drop_far && self.pairs.len() > lattice {
            let c = &self.contacts;
            let (p, pos) = (&self.pairs, &self.automata.pos);
            let keep: Vec<bool> = (0..p.len())
                .map(|k| {
                    if k < lattice || p.state[k] == pair_state::LINKED || p.active[k] {
                        return true;
                    }
                    let [i, j] = p.ij[k];
                    let (i, j) = (i as usize, j as usize);
                    let reach = c.contact_distance(i, j) + c.skin;
                    (pos[j] - pos[i]).norm_squared() < reach * reach
                })
                .collect();
            if keep.iter().any(|&k| !k) {
                self.pairs.retain(&keep);
                self.incidence = Incidence::new(n, &self.pairs.ij);
            }
        }
        let found = self.contact_candidates();
        for &[i, j] in &found {
            let (iu, ju) = (i as usize, j as usize);
            let c = &self.contacts;
            let d = self.automata.pos[ju] - self.automata.pos[iu];
            let r = d.norm();
            if r <= 0.0 {
                // Coincident centres: no normal; left out.
                continue;
            }
            let q0 = [0.5 * c.size[iu], 0.5 * c.size[ju]];
            let area = c.face[iu].min(c.face[ju]);
            let ci = &self.consts[self.automata.material[iu] as usize];
            let cj = &self.consts[self.automata.material[ju] as usize];
            let (si, sj) = (q0[0] / ci.two_g, q0[1] / cj.two_g);
            let compliance = si + sj;
            self.pairs.push_contact(
                [i, j],
                area,
                q0,
                r,
                d * (1.0 / r),
                compliance,
                si / compliance,
            );
        }
        if !found.is_empty() {
            Self::fit_increments(&mut self.pairs);
            self.incidence = Incidence::new(n, &self.pairs.ij);
        }
        let c = &mut self.contacts;
        c.build_pos.clear();
        c.build_pos.extend_from_slice(&self.automata.pos);
        c.builds += 1;
    }
}
