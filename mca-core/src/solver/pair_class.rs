//! The constants of a pair that stay fixed through a run, stored once per distinct set.
//!
//! A lattice packing has one or a few distinct sets of pair constants (face area, lever
//! arms, compliance, series weight, couple stiffnesses), so each pair holds a class
//! index into a small table instead of its own copy: 4 bytes a pair instead of 56 in 3D,
//! and less memory traffic in every pair pass. The table is built from the actual
//! values, deduplicated bit for bit, so pairs with constants of their own (interfaces
//! between materials, cells of other sizes, faces at free surfaces, new contacts) get
//! their own rows and every pair reads exactly the values it was set up with.

use crate::math::Real;
use std::collections::HashMap;

/// Constants of one pair class.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairConstants {
    /// Face area `S`, m^2.
    pub area: Real,
    /// Reference lever arms `[q0_ij, q0_ji]`, m.
    pub q0: [Real; 2],
    /// Pair compliance `C = q0_i / 2G_i + q0_j / 2G_j`, m/Pa.
    pub compliance: Real,
    /// Series weight of side `i`, `w_i = q0_i / (2 G_i C)` (`w_j = 1 - w_i`).
    pub weight: Real,
    /// Bending and torsion stiffness `[k_b, k_t]`, N m/rad.
    pub couple_stiffness: [Real; 2],
}

impl PairConstants {
    /// The bit patterns of all values: the deduplication key (so `0.0` and `-0.0`, or
    /// two NaNs of different payload, are different classes).
    fn bits(&self) -> [u64; 7] {
        [
            self.area.to_bits(),
            self.q0[0].to_bits(),
            self.q0[1].to_bits(),
            self.compliance.to_bits(),
            self.weight.to_bits(),
            self.couple_stiffness[0].to_bits(),
            self.couple_stiffness[1].to_bits(),
        ]
    }
}

/// The table of distinct pair constants. Rows are only added: a class no pair uses any
/// more (a dropped contact) stays.
#[derive(Clone, Debug, Default)]
pub struct PairClasses {
    rows: Vec<PairConstants>,
    index: HashMap<[u64; 7], u32>,
}

impl PairClasses {
    /// The class of `c`: an existing row with the same bits, or a new one.
    pub fn intern(&mut self, c: PairConstants) -> u32 {
        let next = self.rows.len() as u32;
        let class = *self.index.entry(c.bits()).or_insert(next);
        if class == next {
            self.rows.push(c);
        }
        class
    }

    /// The rows, indexed by class.
    #[inline]
    pub fn rows(&self) -> &[PairConstants] {
        &self.rows
    }

    /// Number of classes.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True when there is no class.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Heap bytes of the rows and the index (its buckets of key, value and one control
    /// byte), bytes.
    pub fn heap_bytes(&self) -> usize {
        self.rows.capacity() * size_of::<PairConstants>()
            + self.index.capacity() * (size_of::<([u64; 7], u32)>() + 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(area: Real, w: Real) -> PairConstants {
        PairConstants {
            area,
            q0: [0.5, 0.5],
            compliance: 1e-12,
            weight: w,
            couple_stiffness: [1.0, 2.0],
        }
    }

    #[test]
    fn equal_bits_share_a_class_and_any_difference_gets_its_own() {
        let mut t = PairClasses::default();
        let a = t.intern(row(1.0, 0.5));
        assert_eq!(t.intern(row(1.0, 0.5)), a);
        // One ulp apart, and zeros of either sign, are distinct.
        let b = t.intern(row(1.0, 0.5 + Real::EPSILON / 2.0));
        let z = t.intern(row(0.0, 0.5));
        let nz = t.intern(row(-0.0, 0.5));
        assert_eq!(t.len(), 4);
        assert!(a != b && z != nz);
        assert_eq!(t.rows()[b as usize].weight, 0.5 + Real::EPSILON / 2.0);
        assert_eq!(
            t.rows()[nz as usize].area.to_bits(),
            (-0.0 as Real).to_bits()
        );
    }
}
