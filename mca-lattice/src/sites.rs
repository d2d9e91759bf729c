//! Enumeration of the sites of a lattice described by a rectangular cell and a motif.
//!
//! Every lattice of this crate is a rectangular (orthorhombic) supercell repeated along
//! the axes, with a few motif sites in each cell; a site sits at the origin.

use mca_core::math::{Dim, Real};

/// A rectangular repeat cell with its motif, all lengths in m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RectCell<const M: usize> {
    /// Edge lengths of the repeat cell along x, y, z (z unused in 2D), m.
    pub edges: [Real; 3],
    /// Motif sites inside the cell, each component in `[0, edge)`, m.
    pub motif: [[Real; 3]; M],
}

impl<const M: usize> RectCell<M> {
    /// Calls `f` for every site inside the closed box `[lo, hi]`, ordered by cell
    /// (x fastest, then y, then z) and by motif index inside a cell.
    pub fn for_each_site<D: Dim>(
        &self,
        lo: &D::Vector,
        hi: &D::Vector,
        f: &mut dyn FnMut(D::Vector),
    ) {
        let mut lo_c = [0.0; 3];
        let mut hi_c = [0.0; 3];
        let mut first = [0i64; 3];
        let mut last = [0i64; 3];
        for k in 0..D::N {
            lo_c[k] = D::component(lo, k);
            hi_c[k] = D::component(hi, k);
            if lo_c[k].is_nan() || hi_c[k].is_nan() || lo_c[k] > hi_c[k] {
                return; // empty or NaN box
            }
            // n c + m >= lo with m < c needs n > lo / c - 1; n c + m <= hi with m >= 0
            // needs n <= hi / c.
            first[k] = (lo_c[k] / self.edges[k]).floor() as i64 - 1;
            last[k] = (hi_c[k] / self.edges[k]).floor() as i64;
        }
        let (z0, z1) = if D::N == 3 {
            (first[2], last[2])
        } else {
            (0, 0)
        };
        let mut c = [0.0; 3];
        for nz in z0..=z1 {
            for ny in first[1]..=last[1] {
                for nx in first[0]..=last[0] {
                    let base = [
                        nx as Real * self.edges[0],
                        ny as Real * self.edges[1],
                        nz as Real * self.edges[2],
                    ];
                    'motif: for m in &self.motif {
                        for k in 0..D::N {
                            c[k] = base[k] + m[k];
                            if c[k] < lo_c[k] || c[k] > hi_c[k] {
                                continue 'motif;
                            }
                        }
                        f(D::vector(&c[..D::N]));
                    }
                }
            }
        }
    }

    /// Number of sites per unit cell volume (per unit area in 2D), 1/m^N.
    #[cfg(test)]
    pub fn density(&self, n: usize) -> Real {
        M as Real / self.edges[..n].iter().product::<Real>()
    }
}
