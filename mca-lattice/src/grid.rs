//! The neighbour-search cell grid: cell coordinates for the Morton order and the
//! lookup of occupied cells.

use crate::error::LatticeError;
use mca_core::math::{Dim, Real};

/// Uniform cell grid over the bounding box of the automata.
pub(crate) struct Grid<D: Dim> {
    lo: D::Vector,
    inv_h: Real,
    dims: [u64; 3],
}

impl<D: Dim> Grid<D> {
    pub(crate) fn new(lo: D::Vector, hi: &D::Vector, h: Real) -> Result<Self, LatticeError> {
        let limit: u64 = if D::N == 3 { 1 << 21 } else { 1 << 31 };
        let mut dims = [1u64; 3];
        for (k, dim) in dims.iter_mut().enumerate().take(D::N) {
            let span = (D::component(hi, k) - D::component(&lo, k)) / h;
            let cells = span.floor() + 1.0;
            if cells.is_nan() || cells > limit as Real {
                return Err(LatticeError::TooManyCells {
                    axis: k,
                    cells: cells as u64,
                    limit,
                });
            }
            *dim = cells as u64;
        }
        Ok(Grid {
            lo,
            inv_h: 1.0 / h,
            dims,
        })
    }

    /// Cell coordinates of a point inside the grid (z = 0 in 2D).
    #[inline]
    pub(crate) fn cell(&self, x: &D::Vector) -> [u32; 3] {
        let mut c = [0u32; 3];
        for (k, ck) in c.iter_mut().enumerate().take(D::N) {
            let t = ((D::component(x, k) - D::component(&self.lo, k)) * self.inv_h) as u64;
            *ck = t.min(self.dims[k] - 1) as u32;
        }
        c
    }

    /// Coordinates of a cell given as signed integers, if it lies in the grid.
    #[inline]
    fn checked(&self, c: [i64; 3]) -> Option<[u32; 3]> {
        let mut out = [0u32; 3];
        for k in 0..3 {
            if c[k] < 0 || c[k] as u64 >= self.dims[k] {
                return None;
            }
            out[k] = c[k] as u32;
        }
        Some(out)
    }
}

/// Occupied cell -> run index, as a dense table when the grid is not much larger than
/// the number of automata, else by binary search in the sorted Morton keys.
pub(crate) enum CellIndex {
    /// `table[cx + nx (cy + ny cz)]` = run index + 1, 0 for an empty cell.
    Dense(Vec<u32>),
    /// Sorted Morton keys of the occupied cells, one per run.
    Sparse(Vec<u64>),
}

impl CellIndex {
    pub(crate) fn new<D: Dim>(
        grid: &Grid<D>,
        positions: &[D::Vector],
        run_start: &[u32],
        run_key: Vec<u64>,
        n: usize,
    ) -> Self {
        let cells = grid.dims.iter().map(|&x| x as u128).product::<u128>();
        if cells <= 8 * n as u128 + 4096 {
            let mut table = vec![0u32; cells as usize];
            for r in 0..run_start.len() - 1 {
                let c = grid.cell(&positions[run_start[r] as usize]);
                table[Self::linear(grid, &c)] = r as u32 + 1;
            }
            CellIndex::Dense(table)
        } else {
            CellIndex::Sparse(run_key)
        }
    }

    #[inline]
    fn linear<D: Dim>(grid: &Grid<D>, c: &[u32; 3]) -> usize {
        (c[0] as u64 + grid.dims[0] * (c[1] as u64 + grid.dims[1] * c[2] as u64)) as usize
    }

    /// Run index of the cell `c`, `None` when outside the grid or empty.
    #[inline]
    pub(crate) fn run_of<D: Dim>(&self, grid: &Grid<D>, c: [i64; 3]) -> Option<usize> {
        let c = grid.checked(c)?;
        match self {
            CellIndex::Dense(table) => match table[Self::linear(grid, &c)] {
                0 => None,
                r => Some(r as usize - 1),
            },
            CellIndex::Sparse(keys) => keys.binary_search(&D::morton(&c[..D::N])).ok(),
        }
    }
}
