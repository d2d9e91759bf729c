//! Hand-built packings for the crate's unit tests: square and simple-cubic blocks with
//! consistent Voronoi cells (the lattice crate's generators are tested on their own;
//! these keep the core's tests self-contained).

use crate::math::{Dim, Real, D2, D3};
use crate::packing::{Packing, PairGeometry};

/// Square block of `nx` x `ny` automata of size `d` (m), unit thickness, centres at
/// `(x + offset) d`; pairs in row order, the `+x` neighbour before the `+y` one.
pub(crate) fn square(nx: usize, ny: usize, d: Real, offset: Real) -> Packing<D2> {
    let mut positions = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            positions.push(D2::vector(&[
                (x as Real + offset) * d,
                (y as Real + offset) * d,
            ]));
        }
    }
    let id = |x: usize, y: usize| (y * nx + x) as u32;
    let mut pairs = Vec::new();
    for y in 0..ny {
        for x in 0..nx {
            let g = |j| PairGeometry {
                i: id(x, y),
                j,
                area: d,
                q0: [0.5 * d, 0.5 * d],
                face_inertia: d * d * d / 12.0,
                face_polar: 0.0,
            };
            if x + 1 < nx {
                pairs.push(g(id(x + 1, y)));
            }
            if y + 1 < ny {
                pairs.push(g(id(x, y + 1)));
            }
        }
    }
    Packing {
        lattice: "square".into(),
        spacing: d,
        thickness: 1.0,
        volumes: vec![d * d; positions.len()],
        materials: vec![0; positions.len()],
        positions,
        pairs,
    }
}

/// Simple-cubic block of `n^3` automata of size `d` (m), centres at `(x + jitter()) d`
/// per coordinate (`jitter` is called in x, y, z order per automaton).
pub(crate) fn cubic(n: usize, d: Real, mut jitter: impl FnMut() -> Real) -> Packing<D3> {
    let mut positions = Vec::new();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let px = (x as Real + jitter()) * d;
                let py = (y as Real + jitter()) * d;
                let pz = (z as Real + jitter()) * d;
                positions.push(D3::vector(&[px, py, pz]));
            }
        }
    }
    let id = |x: usize, y: usize, z: usize| ((z * n + y) * n + x) as u32;
    let mut pairs = Vec::new();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let g = |j| PairGeometry {
                    i: id(x, y, z),
                    j,
                    area: d * d,
                    q0: [0.5 * d, 0.5 * d],
                    face_inertia: d.powi(4) / 12.0,
                    face_polar: d.powi(4) / 6.0,
                };
                if x + 1 < n {
                    pairs.push(g(id(x + 1, y, z)));
                }
                if y + 1 < n {
                    pairs.push(g(id(x, y + 1, z)));
                }
                if z + 1 < n {
                    pairs.push(g(id(x, y, z + 1)));
                }
            }
        }
    }
    Packing {
        lattice: "sc".into(),
        spacing: d,
        thickness: 1.0,
        volumes: vec![d * d * d; positions.len()],
        materials: vec![0; positions.len()],
        positions,
        pairs,
    }
}
