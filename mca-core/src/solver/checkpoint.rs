//! Export and import of the complete solver state as plain named columns, for
//! checkpoints that continue a run bit for bit.
//!
//! A [`Snapshot`] holds every per-automaton and per-pair array that carries over from one
//! step to the next, plus the time, step count, energy accounts and reactions, and for
//! each rigid body `k` its displacement, reaction, work and contact history (columns
//! `rigid.<k>.*`, present only when the scene has rigid bodies). What is
//! derived from the scene (split constants, boundary masks, incidence) or is scratch of a
//! single step is not stored: the importing solver is set up from the same scene first.
//! The file format around it belongs to the program that writes it; this module only
//! fixes the column names, widths and meaning ([`SNAPSHOT_VERSION`]).
//!
//! The constitutive state `R::State` is opaque here: the caller passes an encoder to
//! `f64` values and the matching decoder.

use super::pivot_history::PivotHistory;
use super::{Energy, Solver};
use crate::error::{Error, Result};
use crate::math::{Dim, Real, Sym3, SymTensor, VectorSpace};
use crate::response::ResponseFunction;
use crate::switching::SwitchingCriterion;

/// Version of the column layout; bump it when a column is added, removed or changes
/// meaning.
pub const SNAPSHOT_VERSION: u32 = 2;

/// The values of one column, row after row.
#[derive(Clone, Debug, PartialEq)]
pub enum ColumnData {
    /// 64-bit floats.
    F64(Vec<Real>),
    /// Unsigned 64-bit integers.
    U64(Vec<u64>),
    /// Unsigned 32-bit integers.
    U32(Vec<u32>),
    /// Unsigned 16-bit integers.
    U16(Vec<u16>),
    /// Bytes (also booleans as 0/1).
    U8(Vec<u8>),
}

impl ColumnData {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            ColumnData::F64(v) => v.len(),
            ColumnData::U64(v) => v.len(),
            ColumnData::U32(v) => v.len(),
            ColumnData::U16(v) => v.len(),
            ColumnData::U8(v) => v.len(),
        }
    }

    /// True when there is no value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// `f64`, `u64`, `u32`, `u16` or `u8`.
    pub fn type_name(&self) -> &'static str {
        match self {
            ColumnData::F64(_) => "f64",
            ColumnData::U64(_) => "u64",
            ColumnData::U32(_) => "u32",
            ColumnData::U16(_) => "u16",
            ColumnData::U8(_) => "u8",
        }
    }

    /// Size of one value in bytes.
    pub fn value_size(&self) -> usize {
        match self {
            ColumnData::F64(_) | ColumnData::U64(_) => 8,
            ColumnData::U32(_) => 4,
            ColumnData::U16(_) => 2,
            ColumnData::U8(_) => 1,
        }
    }
}

/// One named column of `width` values per row.
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    /// Name, e.g. `automata.pos` or `pairs.sigma`.
    pub name: String,
    /// Values per row (3 for a 3D vector, 6 for a symmetric tensor).
    pub width: usize,
    /// The values.
    pub data: ColumnData,
}

/// The complete state of a solver as plain columns.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Column layout version ([`SNAPSHOT_VERSION`] when exported by this build).
    pub version: u32,
    /// Spatial dimension, 2 or 3.
    pub dimension: usize,
    /// Automata (owned and ghosts).
    pub automata: usize,
    /// Owned automata.
    pub owned: usize,
    /// Pairs.
    pub pairs: usize,
    /// The columns.
    pub columns: Vec<Column>,
}

impl Snapshot {
    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&Column> {
        self.columns.iter().find(|c| c.name == name)
    }

    /// Bytes of all column values.
    pub fn bytes(&self) -> usize {
        self.columns
            .iter()
            .map(|c| c.data.len() * c.data.value_size())
            .sum()
    }
}

fn invalid(why: String) -> Error {
    Error::Invalid {
        what: "checkpoint".into(),
        why,
    }
}

fn flat<V: VectorSpace>(v: &[V]) -> Vec<Real> {
    let w = V::len();
    let mut out = Vec::with_capacity(v.len() * w);
    for x in v {
        for k in 0..w {
            out.push(x.get(k));
        }
    }
    out
}

fn flat_sym<T: SymTensor>(v: &[T]) -> Vec<Real> {
    let mut out = Vec::with_capacity(v.len() * 6);
    for t in v {
        out.extend_from_slice(&t.to_sym3().c);
    }
    out
}

fn unflat<V: VectorSpace>(data: &[Real]) -> Vec<V> {
    let w = V::len();
    data.chunks_exact(w)
        .map(|c| {
            let mut x = V::zero();
            for (k, &ck) in c.iter().enumerate() {
                x.set(k, ck);
            }
            x
        })
        .collect()
}

fn unflat_sym<T: SymTensor>(data: &[Real]) -> Vec<T> {
    data.chunks_exact(6)
        .map(|c| {
            let mut s = Sym3::default();
            s.c.copy_from_slice(c);
            T::from_sym3(&s)
        })
        .collect()
}

/// Builds the column list.
struct Writer(Vec<Column>);

impl Writer {
    fn put(&mut self, name: &str, width: usize, data: ColumnData) {
        self.0.push(Column {
            name: name.into(),
            width,
            data,
        });
    }
    fn f64s(&mut self, name: &str, width: usize, v: Vec<Real>) {
        self.put(name, width, ColumnData::F64(v));
    }
    fn vectors<V: VectorSpace>(&mut self, name: &str, v: &[V]) {
        self.f64s(name, V::len(), flat(v));
    }
}

/// Looks columns up by name and checks their type and length.
struct Reader<'a> {
    snap: &'a Snapshot,
}

impl<'a> Reader<'a> {
    fn get(&self, name: &str, width: usize, rows: usize) -> Result<&'a ColumnData> {
        let c = self
            .snap
            .column(name)
            .ok_or_else(|| invalid(format!("column `{name}` is missing")))?;
        if c.width != width || c.data.len() != width * rows {
            return Err(invalid(format!(
                "column `{name}` has {} values of width {}; expected {rows} rows of width {width}",
                c.data.len(),
                c.width
            )));
        }
        Ok(&c.data)
    }
    fn f64s(&self, name: &str, width: usize, rows: usize) -> Result<&'a [Real]> {
        match self.get(name, width, rows)? {
            ColumnData::F64(v) => Ok(v),
            other => Err(invalid(format!(
                "column `{name}` holds {}, expected f64",
                other.type_name()
            ))),
        }
    }
    fn vectors<V: VectorSpace>(&self, name: &str, rows: usize) -> Result<Vec<V>> {
        Ok(unflat(self.f64s(name, V::len(), rows)?))
    }
    fn syms<T: SymTensor>(&self, name: &str, rows: usize) -> Result<Vec<T>> {
        Ok(unflat_sym(self.f64s(name, 6, rows)?))
    }
    fn u64s(&self, name: &str, width: usize, rows: usize) -> Result<&'a [u64]> {
        match self.get(name, width, rows)? {
            ColumnData::U64(v) => Ok(v),
            other => Err(invalid(format!(
                "column `{name}` holds {}, expected u64",
                other.type_name()
            ))),
        }
    }
    fn u32s(&self, name: &str, width: usize, rows: usize) -> Result<&'a [u32]> {
        match self.get(name, width, rows)? {
            ColumnData::U32(v) => Ok(v),
            other => Err(invalid(format!(
                "column `{name}` holds {}, expected u32",
                other.type_name()
            ))),
        }
    }
    fn u16s(&self, name: &str, rows: usize) -> Result<&'a [u16]> {
        match self.get(name, 1, rows)? {
            ColumnData::U16(v) => Ok(v),
            other => Err(invalid(format!(
                "column `{name}` holds {}, expected u16",
                other.type_name()
            ))),
        }
    }
    fn u8s(&self, name: &str, rows: usize) -> Result<&'a [u8]> {
        match self.get(name, 1, rows)? {
            ColumnData::U8(v) => Ok(v),
            other => Err(invalid(format!(
                "column `{name}` holds {}, expected u8",
                other.type_name()
            ))),
        }
    }
}

impl<D: Dim, R: ResponseFunction<D>, S: SwitchingCriterion<D>> Solver<D, R, S> {
    /// The complete state as columns. `encode` appends the values of one constitutive
    /// state; it must append the same number of values for every state.
    pub fn export_snapshot(&self, encode: impl Fn(&R::State, &mut Vec<Real>)) -> Snapshot {
        let a = &self.automata;
        let p = &self.pairs;
        let mut w = Writer(Vec::new());
        w.f64s("time", 1, vec![self.time]);
        w.put("step", 1, ColumnData::U64(vec![self.step]));
        let e = &self.energy;
        w.f64s(
            "energy",
            5,
            vec![e.pair_work, e.damping, e.external, e.fracture, e.friction],
        );
        w.put("last_sweeps", 1, ColumnData::U32(vec![self.last_sweeps]));
        w.vectors("reactions", &self.reactions);
        // Automata.
        w.vectors("automata.pos", &a.pos);
        w.vectors("automata.ref_pos", &a.ref_pos);
        w.vectors("automata.vel", &a.vel);
        w.vectors("automata.angvel", &a.angvel);
        w.vectors("automata.force", &a.force);
        w.vectors("automata.torque", &a.torque);
        w.f64s("automata.inv_mass", 1, a.inv_mass.clone());
        w.f64s("automata.mass", 1, a.mass.clone());
        w.f64s("automata.inertia", 1, a.inertia.clone());
        w.f64s("automata.volume", 1, a.volume.clone());
        w.put("automata.material", 1, ColumnData::U16(a.material.clone()));
        let (stress, pivot) = self.stress_state();
        w.f64s("automata.stress", 6, flat_sym(&stress));
        w.vectors("automata.skew", &self.skews());
        w.f64s("automata.pivot", 1, pivot.into_owned());
        w.f64s("automata.dpivot", 1, a.dpivot.clone());
        // Columns of every automaton, also where the solver keeps no such array.
        let n = a.len();
        w.f64s(
            "automata.sigma_zz",
            1,
            (0..n).map(|i| a.sigma_zz_of(i)).collect(),
        );
        let rf = (0..n).map(|i| a.return_factor_of(i)).collect();
        w.f64s("automata.return_factor", 1, rf);
        let mut state = Vec::new();
        for s in &a.state {
            encode(s, &mut state);
        }
        let width = if a.state.is_empty() {
            0
        } else {
            state.len() / a.state.len()
        };
        w.f64s("automata.state", width, state);
        let broken = (0..n).map(|i| a.broken_of(i)).collect();
        w.put("automata.broken", 1, ColumnData::U32(broken));
        if !self.plastic_work.return_ratio.is_empty() {
            let ratio = &self.plastic_work.return_ratio;
            w.f64s("plastic.return_ratio", 1, ratio.clone());
        }
        if let Some((corrections, depth)) = self.pivot_work.history.columns() {
            w.f64s("pivot.corrections", 2, corrections);
            w.put(
                "pivot.history_steps",
                1,
                ColumnData::U32(vec![depth.into()]),
            );
        }
        // Pairs.
        w.put(
            "pairs.ij",
            2,
            ColumnData::U32(p.ij.iter().flatten().copied().collect()),
        );
        // The pair constants are written per pair (the class table is rebuilt on import).
        w.f64s("pairs.area", 1, p.per_pair(|c| c.area));
        w.f64s("pairs.q0", 2, p.per_pair(|c| c.q0).concat());
        w.f64s("pairs.lever", 1, p.lever.clone());
        let dist0 = (0..p.len()).map(|k| p.reference_distance(k, &a.ref_pos));
        w.f64s("pairs.dist0", 1, dist0.collect());
        w.f64s("pairs.dist", 1, p.dist.clone());
        w.vectors("pairs.normal", &p.normal);
        w.f64s("pairs.sigma", 1, p.sigma.clone());
        w.vectors("pairs.tau", &p.tau);
        w.vectors("pairs.couple", &p.couple);
        w.f64s("pairs.compliance", 1, p.per_pair(|c| c.compliance));
        w.f64s("pairs.weight", 1, p.per_pair(|c| c.weight));
        w.f64s(
            "pairs.couple_stiffness",
            2,
            p.per_pair(|c| c.couple_stiffness).concat(),
        );
        w.put("pairs.state", 1, ColumnData::U8(p.state.clone()));
        // Scenes without switching keep no state of unlinked pairs: all zeros.
        let m = p.len();
        let gap = if p.gap.is_empty() {
            vec![0.0; m]
        } else {
            p.gap.clone()
        };
        w.f64s("pairs.gap", 1, gap);
        let closed = if p.closed_steps.is_empty() {
            vec![0; m]
        } else {
            p.closed_steps.clone()
        };
        w.put("pairs.closed_steps", 1, ColumnData::U32(closed));
        w.f64s("pairs.dr", 1, p.dr.clone());
        // `pairs.dl` and `pairs.dphi` are scratch of a step, rebuilt by the next one.
        w.put(
            "pairs.active",
            1,
            ColumnData::U8(p.active.iter().map(|&b| b as u8).collect()),
        );
        // Search for new contacts: positions at the last build (no rows before the
        // first) and the build count.
        w.vectors("contacts.build_pos", &self.contacts.build_pos);
        w.put(
            "contacts.builds",
            1,
            ColumnData::U64(vec![self.contacts.builds]),
        );
        // Rigid bodies (no columns without them).
        for (k, b) in self.rigid.bodies.iter().enumerate() {
            let col = |what: &str| format!("rigid.{k}.{what}");
            w.vectors(&col("displacement"), &[b.displacement]);
            w.vectors(&col("reaction"), &[b.reaction]);
            w.f64s(&col("work"), 1, vec![b.work]);
            w.put(&col("contacts"), 1, ColumnData::U32(vec![b.contacts]));
            let h = &b.history;
            w.put(&col("state"), 1, ColumnData::U8(h.state.clone()));
            w.vectors(&col("normal"), &h.normal);
            w.vectors(&col("tangent"), &h.tangent);
            w.vectors(&col("force"), &h.force);
        }
        Snapshot {
            version: SNAPSHOT_VERSION,
            dimension: D::N,
            automata: a.len(),
            owned: a.owned,
            pairs: p.len(),
            columns: w.0,
        }
    }

    /// Replaces the state with a snapshot exported from a solver of the same scene.
    /// `decode` reads one constitutive state from the values `encode` wrote.
    ///
    /// Refuses, leaving the solver unchanged, a snapshot of another layout version,
    /// dimension, automaton count, packing pairs or material assignment, or with a
    /// missing or malformed column. Pairs after the packing's (new contacts) are taken
    /// from the snapshot and the incidence is rebuilt.
    pub fn import_snapshot(
        &mut self,
        snap: &Snapshot,
        decode: impl Fn(&[Real]) -> R::State,
    ) -> Result<()> {
        if snap.version != SNAPSHOT_VERSION {
            return Err(invalid(format!(
                "column layout version {} (this build reads version {SNAPSHOT_VERSION})",
                snap.version
            )));
        }
        if snap.dimension != D::N {
            return Err(invalid(format!(
                "it holds a {}D state, but the scene is {}D",
                snap.dimension,
                D::N
            )));
        }
        let n = self.automata.len();
        // The packing's pairs come first; new contacts (formulation 9.2) may follow.
        let lattice = self.contacts.lattice_pairs;
        let m = snap.pairs;
        if snap.automata != n || snap.owned != self.automata.owned || m < lattice {
            return Err(invalid(format!(
                "it holds {} automata and {m} pairs, but the scene has {n} automata and \
                 {lattice} pairs: it was written for another scene",
                snap.automata
            )));
        }
        let r = Reader { snap };
        let ij: Vec<[u32; 2]> = r
            .u32s("pairs.ij", 2, m)?
            .chunks_exact(2)
            .map(|c| [c[0], c[1]])
            .collect();
        if ij[..lattice] != self.pairs.ij[..lattice] {
            return Err(invalid(
                "its pairs join other automata than the scene's: it was written for another scene"
                    .into(),
            ));
        }
        if let Some(bad) = ij[lattice..]
            .iter()
            .find(|p| !(p[0] < p[1] && (p[1] as usize) < n))
        {
            return Err(invalid(format!(
                "it holds a contact between automata {} and {}, which is not a pair `i < j` of \
                 the scene's {n} automata",
                bad[0], bad[1]
            )));
        }
        let build_pos: Vec<D::Vector> = {
            let rows = r
                .snap
                .column("contacts.build_pos")
                .map_or(0, |c| c.data.len() / D::N.max(1));
            if rows != 0 && rows != n {
                return Err(invalid(format!(
                    "column `contacts.build_pos` has {rows} rows; expected 0 or {n}"
                )));
            }
            r.vectors("contacts.build_pos", rows)?
        };
        let builds = r.u64s("contacts.builds", 1, 1)?[0];
        let material = r.u16s("automata.material", n)?.to_vec();
        if material != self.automata.material {
            return Err(invalid(
                "its automata have other materials than the scene's: it was written for another \
                 scene"
                    .into(),
            ));
        }
        let nbc = self.velocity_bcs.len();
        let reactions: Vec<D::Vector> = r.vectors("reactions", nbc).map_err(|_| {
            invalid(format!(
                "it holds the reactions of another number of [[boundary]] conditions (the scene \
                 has {nbc})"
            ))
        })?;
        let state_col = r
            .snap
            .column("automata.state")
            .ok_or_else(|| invalid("column `automata.state` is missing".into()))?;
        let sw = state_col.width;
        let state_vals = r.f64s("automata.state", sw, n)?;
        let state: Vec<R::State> = if sw == 0 {
            (0..n).map(|_| decode(&[])).collect()
        } else {
            state_vals.chunks_exact(sw).map(&decode).collect()
        };
        let energy = r.f64s("energy", 5, 1)?;
        let one = |name: &str| -> Result<Vec<Real>> { Ok(r.f64s(name, 1, n)?.to_vec()) };
        let pone = |name: &str| -> Result<Vec<Real>> { Ok(r.f64s(name, 1, m)?.to_vec()) };
        let pair2 = |name: &str| -> Result<Vec<[Real; 2]>> {
            Ok(r.f64s(name, 2, m)?
                .chunks_exact(2)
                .map(|c| [c[0], c[1]])
                .collect())
        };
        let (area, q0) = (pone("pairs.area")?, pair2("pairs.q0")?);
        let (compliance, weight) = (pone("pairs.compliance")?, pone("pairs.weight")?);
        let couple_stiffness = pair2("pairs.couple_stiffness")?;
        let mut classes = super::PairClasses::default();
        let class: Vec<u32> = (0..m)
            .map(|k| {
                classes.intern(super::PairConstants {
                    area: area[k],
                    q0: q0[k],
                    compliance: compliance[k],
                    weight: weight[k],
                    couple_stiffness: couple_stiffness[k],
                })
            })
            .collect();
        // Read everything before touching the solver.
        let new_automata = super::Automata {
            owned: self.automata.owned,
            pos: r.vectors("automata.pos", n)?,
            ref_pos: r.vectors("automata.ref_pos", n)?,
            vel: r.vectors("automata.vel", n)?,
            angvel: r.vectors("automata.angvel", n)?,
            force: r.vectors("automata.force", n)?,
            torque: r.vectors("automata.torque", n)?,
            inv_mass: one("automata.inv_mass")?,
            mass: one("automata.mass")?,
            inertia: one("automata.inertia")?,
            volume: one("automata.volume")?,
            material,
            stress: r.syms("automata.stress", n)?,
            // Kept by no step (gathered on demand); read to check the column.
            skew: r
                .vectors::<D::AngVector>("automata.skew", n)
                .map(|_| Vec::new())?,
            pivot: one("automata.pivot")?,
            dpivot: one("automata.dpivot")?,
            sigma_zz: one("automata.sigma_zz")?,
            return_factor: one("automata.return_factor")?,
            state,
            broken: r.u32s("automata.broken", 1, n)?.to_vec(),
        };
        let new_pairs = super::Pairs {
            ij,
            class,
            classes,
            lever: pone("pairs.lever")?,
            dist0: pone("pairs.dist0")?,
            dist: pone("pairs.dist")?,
            normal: r.vectors("pairs.normal", m)?,
            sigma: pone("pairs.sigma")?,
            tau: r.vectors("pairs.tau", m)?,
            couple: r.vectors("pairs.couple", m)?,
            state: r.u8s("pairs.state", m)?.to_vec(),
            gap: pone("pairs.gap")?,
            closed_steps: r.u32s("pairs.closed_steps", 1, m)?.to_vec(),
            dr: pone("pairs.dr")?,
            // Scratch of a step: sized for this solver below.
            dl: Vec::new(),
            tau_dl: Vec::new(),
            dphi: Vec::new(),
            active: r.u8s("pairs.active", m)?.iter().map(|&b| b != 0).collect(),
        };
        let mut bodies = self.rigid.bodies.clone();
        for (k, b) in bodies.iter_mut().enumerate() {
            let col = |what: &str| format!("rigid.{k}.{what}");
            let missing = |e: Error| {
                invalid(format!(
                    "it holds no valid state of rigid body {k} (`{}`): {e}",
                    b.name
                ))
            };
            b.displacement = r.vectors(&col("displacement"), 1).map_err(missing)?[0];
            b.reaction = r.vectors(&col("reaction"), 1).map_err(missing)?[0];
            b.work = r.f64s(&col("work"), 1, 1).map_err(missing)?[0];
            b.contacts = r.u32s(&col("contacts"), 1, 1).map_err(missing)?[0];
            b.history.state = r.u8s(&col("state"), n).map_err(missing)?.to_vec();
            b.history.normal = r.vectors(&col("normal"), n).map_err(missing)?;
            b.history.tangent = r.vectors(&col("tangent"), n).map_err(missing)?;
            b.history.force = r.vectors(&col("force"), n).map_err(missing)?;
        }
        let nb = bodies.len();
        if snap.column(&format!("rigid.{nb}.state")).is_some() {
            return Err(invalid(format!(
                "it holds more rigid bodies than the scene's {nb}"
            )));
        }
        // The corrector's predictor (1 without it: checkpoints from before it existed).
        let return_ratio = match snap.column("plastic.return_ratio") {
            Some(_) if R::HAS_CORRECTION => one("plastic.return_ratio")?,
            _ if R::HAS_CORRECTION => vec![1.0; n],
            _ => Vec::new(),
        };
        // The start of the pivot sweeps (none: checkpoints from before it existed, or
        // runs that start from the local predictor).
        let history = match snap.column("pivot.history_steps") {
            Some(_) => {
                let depth = r.u32s("pivot.history_steps", 1, 1)?[0];
                let flat = r.f64s("pivot.corrections", 2, n)?;
                PivotHistory::from_columns(flat, depth)
            }
            None => PivotHistory::default(),
        };
        let time = r.f64s("time", 1, 1)?[0];
        let step = r.u64s("step", 1, 1)?[0];
        let last_sweeps = r.u32s("last_sweeps", 1, 1)?[0];
        self.automata = new_automata;
        let zz = self.config.mode.has_virtual_zz();
        self.automata.fit_optional(zz, R::HAS_CORRECTION, S::ACTIVE);
        if Self::STRESS_ON_DEMAND {
            // Gathered on demand from the restored pairs (the same values).
            self.automata.drop_stresses();
        }
        if self.pairs.ij != new_pairs.ij {
            self.incidence = super::Incidence::new(n, &new_pairs.ij);
        }
        self.pairs = new_pairs;
        Self::fit_increments(&mut self.pairs);
        self.pairs.fit_unlinked(S::ACTIVE);
        self.pairs_changed();
        self.contacts.build_pos = build_pos;
        self.contacts.builds = builds;
        self.reactions = reactions;
        self.rigid.bodies = bodies;
        self.plastic_work.return_ratio = return_ratio;
        self.pivot_work.history = history;
        self.time = time;
        self.step = step;
        self.last_sweeps = last_sweeps;
        self.stress_current = !Self::STRESS_ON_DEMAND;
        self.energy = Energy {
            pair_work: energy[0],
            damping: energy[1],
            external: energy[2],
            fracture: energy[3],
            friction: energy[4],
        };
        self.watch_reference = None;
        Ok(())
    }
}
