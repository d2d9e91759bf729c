//! Specimen generation: lattice sites inside a shape, Morton ordering, pair search.
//!
//! The steps (all single-threaded, no per-site allocation):
//!
//! 1. sites of the lattice frame are enumerated over the box covering the rotated
//!    shape bounds, moved into the world frame by `x = origin + R y` and kept when the
//!    shape contains them;
//! 2. automata are ordered along a Morton (Z-order) curve of their cell coordinates on
//!    a grid of cell size `~d` (cache locality for the solver);
//! 3. nearest-neighbour pairs (centre distance within `1e-6 d` of `d`) are found on the
//!    same grid, each once with `i < j`, already sorted by `(i, j)`.

use crate::error::LatticeError;
use crate::geom::{inverse_rotated_bounds, orthonormality_error, splat};
use crate::grid::{CellIndex, Grid};
use crate::shape::Shape;
use crate::validate_positive;
use mca_core::lattice::Lattice;
use mca_core::math::{bounds, Dim, Real, VectorSpace};
use mca_core::packing::{Packing, PairGeometry};

/// Relative tolerance on the centre distance `d` of a nearest-neighbour pair.
pub const PAIR_TOLERANCE: Real = 1e-6;

/// Edge of a neighbour-search cell relative to `d` (just above `1 + PAIR_TOLERANCE`,
/// so that every pair lies in adjacent cells).
const CELL_FACTOR: Real = 1.001;

/// Out-of-plane thickness of a lattice's automata, m: 1 in 3D; in 2D recovered from the
/// face numbers `S = l h` and `I_S = h l^3 / 12` of formulation 7.2 as
/// `h = S / l` with `l = sqrt(12 I_S / S)` (exact up to round-off for every 2D lattice
/// of this crate, whose `thickness()` gives the stored value).
pub fn thickness_of<D: Dim>(lattice: &dyn Lattice<D>) -> Real {
    if D::N == 3 {
        return 1.0;
    }
    let s = lattice.face_area();
    let (i, _) = lattice.face_moments();
    let l = (12.0 * i / s).sqrt();
    s / l
}

/// Builder of a [`Packing`]: a lattice, a bounded shape, the lattice orientation and
/// the material regions.
///
/// ```
/// use mca_core::math::D3;
/// use mca_lattice::{Fcc, Shape, SpecimenBuilder};
/// use nalgebra::Vector3;
///
/// let lattice = Fcc::new(1e-3).unwrap();
/// let bar: Shape<D3> = Shape::cuboid(Vector3::zeros(), Vector3::new(1e-2, 5e-3, 5e-3));
/// let packing = SpecimenBuilder::new(&lattice, bar)
///     .region(Shape::ball(Vector3::new(5e-3, 2.5e-3, 2.5e-3), 1e-3), 1)
///     .build()
///     .unwrap();
/// assert!(packing.len() > 100);
/// ```
#[derive(Clone)]
pub struct SpecimenBuilder<'a, D: Dim> {
    lattice: &'a dyn Lattice<D>,
    shape: Shape<D>,
    orientation: D::Rotation,
    origin: Option<D::Vector>,
    regions: Vec<(Shape<D>, u16)>,
}

impl<'a, D: Dim> SpecimenBuilder<'a, D> {
    /// Specimen of `shape` filled with `lattice`; identity orientation, default origin,
    /// every automaton of material 0.
    pub fn new(lattice: &'a dyn Lattice<D>, shape: Shape<D>) -> Self {
        SpecimenBuilder {
            lattice,
            shape,
            orientation: D::rotation_identity(),
            origin: None,
            regions: Vec::new(),
        }
    }

    /// Orientation of the crystal: the rotation `R` taking lattice-frame vectors to the
    /// world frame (`x = origin + R y`). Default: identity.
    pub fn orientation(mut self, rotation: D::Rotation) -> Self {
        self.orientation = rotation;
        self
    }

    /// World position of one lattice site (the lattice origin), m. Default: the lower
    /// corner of the shape bounds plus `d / 2` in every direction, so that an unrotated
    /// SC or square lattice in a box starts `d / 2` inside each lower face. Give it
    /// explicitly to keep the lattice attached to the specimen under rigid motions.
    pub fn origin(mut self, origin: D::Vector) -> Self {
        self.origin = Some(origin);
        self
    }

    /// Adds a material region: automata whose centre lies in `shape` get `material`.
    /// Later regions override earlier ones; centres in no region get material 0.
    pub fn region(mut self, shape: Shape<D>, material: u16) -> Self {
        self.regions.push((shape, material));
        self
    }

    /// Adds several material regions, in order (last match wins).
    pub fn regions(mut self, regions: impl IntoIterator<Item = (Shape<D>, u16)>) -> Self {
        self.regions.extend(regions);
        self
    }

    /// Generates the packing.
    ///
    /// # Errors
    /// [`LatticeError`] for a non-positive spacing or thickness, an invalid or
    /// unbounded shape, a non-orthonormal orientation, an empty specimen, or more than
    /// `u32::MAX` automata.
    pub fn build(&self) -> Result<Packing<D>, LatticeError> {
        generate_with_origin(
            self.lattice,
            &self.shape,
            &self.orientation,
            self.origin.as_ref(),
            &self.regions,
        )
    }
}

/// Generates a packing of `shape` with `lattice` rotated by `orientation` (lattice
/// frame to world frame) and material `regions` (last match wins, default 0); the
/// lattice origin is the default of [`SpecimenBuilder::origin`].
///
/// # Errors
/// As [`SpecimenBuilder::build`].
pub fn generate<D: Dim>(
    lattice: &dyn Lattice<D>,
    shape: &Shape<D>,
    orientation: &D::Rotation,
    regions: &[(Shape<D>, u16)],
) -> Result<Packing<D>, LatticeError> {
    generate_with_origin(lattice, shape, orientation, None, regions)
}

fn generate_with_origin<D: Dim>(
    lattice: &dyn Lattice<D>,
    shape: &Shape<D>,
    orientation: &D::Rotation,
    origin: Option<&D::Vector>,
    regions: &[(Shape<D>, u16)],
) -> Result<Packing<D>, LatticeError> {
    let d = lattice.spacing();
    validate_positive(d, |value| LatticeError::InvalidSpacing { value })?;
    let thickness = thickness_of(lattice);
    validate_positive(thickness, |value| LatticeError::InvalidThickness { value })?;
    shape.validate()?;
    for (region, _) in regions {
        region.validate()?;
    }
    let err = orthonormality_error::<D>(orientation);
    if !err.le(&1e-9) {
        return Err(LatticeError::InvalidOrientation {
            why: format!("{orientation:?} is not orthonormal (error {err:e})"),
        });
    }
    let (lo, hi) = shape.bounds().ok_or(LatticeError::UnboundedShape)?;
    let empty = LatticeError::EmptySpecimen { spacing: d };
    if (0..D::N).any(|k| D::component(&lo, k) > D::component(&hi, k)) {
        return Err(empty);
    }
    let origin = match origin {
        Some(o) if !o.is_finite() => {
            return Err(LatticeError::InvalidShape {
                why: format!("lattice origin {o:?} is not finite"),
            })
        }
        Some(o) => *o,
        None => lo + splat::<D>(0.5 * d),
    };

    // Measure (m^N) of the shape per automaton, for the size estimate.
    let per_site = lattice.cell_volume() / thickness;
    let limit = u32::MAX as usize;
    let box_measure: Real = (0..D::N)
        .map(|k| D::component(&hi, k) - D::component(&lo, k))
        .product();
    let estimate = shape.volume().unwrap_or(box_measure) / per_site;
    if shape.volume().is_some() && estimate > 1.01 * limit as Real + 1e6 {
        return Err(LatticeError::TooManyAutomata {
            count: estimate as u64,
            limit: limit as u64,
        });
    }
    let surface = if D::N == 3 {
        8.0 * estimate.powf(2.0 / 3.0)
    } else {
        6.0 * estimate.sqrt()
    };
    let capacity = (estimate + surface + 16.0).min(limit as Real) as usize;

    // 1. Sites.
    let (mut llo, mut lhi) = inverse_rotated_bounds::<D>(orientation, &origin, &lo, &hi);
    let margin = splat::<D>(PAIR_TOLERANCE * d);
    llo -= margin;
    lhi += margin;
    let mut positions: Vec<D::Vector> = Vec::with_capacity(capacity);
    let mut dropped: u64 = 0;
    lattice.for_each_site(&llo, &lhi, &mut |y| {
        let x = origin + D::rotate(orientation, &y);
        if shape.contains(&x) {
            if positions.len() < limit {
                positions.push(x);
            } else {
                dropped += 1;
            }
        }
    });
    if dropped > 0 {
        return Err(LatticeError::TooManyAutomata {
            count: limit as u64 + dropped,
            limit: limit as u64,
        });
    }
    let Some((plo, phi)) = bounds::<D>(&positions) else {
        return Err(empty);
    };
    let n = positions.len();

    // 2. Morton order on the cell grid.
    let grid = Grid::<D>::new(plo, &phi, CELL_FACTOR * d)?;
    let mut order: Vec<(u64, u32)> = positions
        .iter()
        .enumerate()
        .map(|(i, x)| (D::morton(&grid.cell(x)[..D::N]), i as u32))
        .collect();
    order.sort_unstable();
    let positions: Vec<D::Vector> = {
        let old = positions;
        order.iter().map(|&(_, i)| old[i as usize]).collect()
    };

    // Runs of equal keys are the occupied cells, in increasing key order.
    let mut run_start: Vec<u32> = Vec::with_capacity(n / 2 + 2);
    let mut run_key: Vec<u64> = Vec::with_capacity(n / 2 + 2);
    for (i, &(key, _)) in order.iter().enumerate() {
        if run_key.last() != Some(&key) {
            run_key.push(key);
            run_start.push(i as u32);
        }
    }
    run_start.push(n as u32);
    drop(order);
    let index = CellIndex::new(&grid, &positions, &run_start, run_key, n);

    // 3. Pairs.
    let area = lattice.face_area();
    let (face_inertia, face_polar) = lattice.face_moments();
    let q0 = [0.5 * d, 0.5 * d];
    let r2_lo = (d * (1.0 - PAIR_TOLERANCE)).powi(2);
    let r2_hi = (d * (1.0 + PAIR_TOLERANCE)).powi(2);
    let mut pairs: Vec<PairGeometry> =
        Vec::with_capacity(n.saturating_mul(lattice.coordination()) / 2);
    let (z_lo, z_hi) = if D::N == 3 { (-1i64, 1i64) } else { (0, 0) };
    let mut ranges: Vec<(u32, u32)> = Vec::with_capacity(27);
    for r in 0..run_start.len() - 1 {
        let (s0, e0) = (run_start[r], run_start[r + 1]);
        let c = grid.cell(&positions[s0 as usize]);
        ranges.clear();
        for dz in z_lo..=z_hi {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let nc = [c[0] as i64 + dx, c[1] as i64 + dy, c[2] as i64 + dz];
                    if let Some(q) = index.run_of(&grid, nc) {
                        let (s, e) = (run_start[q], run_start[q + 1]);
                        if e > s0 + 1 {
                            ranges.push((s, e));
                        }
                    }
                }
            }
        }
        // Cells are disjoint index ranges: sorted by start, the j come out ascending.
        ranges.sort_unstable();
        for i in s0..e0 {
            let xi = positions[i as usize];
            for &(s, e) in &ranges {
                for j in s.max(i + 1)..e {
                    let r2 = (positions[j as usize] - xi).norm_squared();
                    if r2 >= r2_lo && r2 <= r2_hi {
                        pairs.push(PairGeometry {
                            i,
                            j,
                            area,
                            q0,
                            face_inertia,
                            face_polar,
                        });
                    }
                }
            }
        }
    }

    // Materials: last matching region wins.
    let materials: Vec<u16> = if regions.is_empty() {
        vec![0; n]
    } else {
        positions
            .iter()
            .map(|x| {
                regions
                    .iter()
                    .rev()
                    .find(|(s, _)| s.contains(x))
                    .map_or(0, |&(_, m)| m)
            })
            .collect()
    };

    Ok(Packing {
        lattice: lattice.name().to_string(),
        spacing: d,
        thickness,
        volumes: vec![lattice.cell_volume(); n],
        positions,
        materials,
        pairs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Fcc, Hcp, Hexagonal, Sc, Square};
    use mca_core::math::{SymTensor, D2, D3};
    use nalgebra::{Vector2, Vector3};

    fn cube(l: Real) -> Shape<D3> {
        Shape::cuboid(Vector3::zeros(), Vector3::new(l, l, l))
    }

    #[test]
    fn sc_box_is_exact() {
        let d = 1e-3;
        let l = Sc::new(d).unwrap();
        let shape = Shape::cuboid(
            Vector3::new(1.0, 2.0, 3.0),
            Vector3::new(1.0 + 10.0 * d, 2.0 + 6.0 * d, 3.0 + 4.0 * d),
        );
        let p = SpecimenBuilder::new(&l, shape).build().unwrap();
        assert_eq!(p.len(), 10 * 6 * 4);
        assert_eq!(p.lattice, "sc");
        assert_eq!(p.thickness, 1.0);
        let total: Real = p.volumes.iter().sum();
        assert!((total - 240.0 * d * d * d).abs() < 1e-12 * total);
        // first site at lo + d/2
        let first = p
            .positions
            .iter()
            .fold(Vector3::repeat(Real::INFINITY), |a, x| a.inf(x));
        assert!((first - Vector3::new(1.0 + 0.5 * d, 2.0 + 0.5 * d, 3.0 + 0.5 * d)).norm() < 1e-12);
        // pairs of a 10 x 6 x 4 grid: 9*6*4 + 10*5*4 + 10*6*3
        assert_eq!(p.pairs.len(), 9 * 6 * 4 + 10 * 5 * 4 + 10 * 6 * 3);
        let coord = p.coordination();
        assert_eq!(*coord.iter().max().unwrap(), 6);
        assert_eq!(coord.iter().filter(|&&c| c == 6).count(), 8 * 4 * 2);
        for w in p.pairs.windows(2) {
            assert!((w[0].i, w[0].j) < (w[1].i, w[1].j));
        }
        let (fi, fp) = l.face_moments();
        for pg in &p.pairs {
            assert!(pg.i < pg.j);
            assert_eq!(pg.q0, [0.5 * d, 0.5 * d]);
            assert_eq!((pg.area, pg.face_inertia, pg.face_polar), (d * d, fi, fp));
        }
    }

    #[test]
    fn interior_consistency_fcc_hcp() {
        let lattices: [&dyn Lattice<D3>; 2] = [&Fcc::new(1.0).unwrap(), &Hcp::new(1.0).unwrap()];
        for l in lattices {
            let p = generate(l, &cube(6.0), &D3::rotation_identity(), &[]).unwrap();
            let coord = p.coordination();
            let a = p.consistency();
            let mut interior = 0;
            for (c, ai) in coord.iter().zip(&a) {
                assert!(*c as usize <= l.coordination());
                if *c as usize == l.coordination() {
                    interior += 1;
                    assert!((*ai - SymTensor::isotropic(1.0)).norm() < 1e-12, "{ai:?}");
                }
            }
            assert!(interior > 50, "{} interior {interior}", l.name());
            let total: Real = p.volumes.iter().sum();
            // surface layer: |N Omega - V| <= 2 rho A (plus corrections) with rho = d/sqrt 2
            assert!(
                (total - 216.0).abs() < 2.0 * 0.71 * 6.0 * 36.0 * 1.2,
                "{total}"
            );
        }
    }

    #[test]
    fn two_d_lattices() {
        let (d, h) = (1e-3, 2e-3);
        let sq = Square::new(d, h).unwrap();
        let shape: Shape<D2> = Shape::cuboid(Vector2::zeros(), Vector2::new(20.0 * d, 10.0 * d));
        let p = generate(&sq, &shape, &D2::rotation_identity(), &[]).unwrap();
        assert_eq!(p.len(), 200);
        assert!((p.thickness - h).abs() < 1e-18);
        assert_eq!(p.pairs.len(), 19 * 10 + 20 * 9);
        let hex = Hexagonal::new(d, h).unwrap();
        let p = generate(&hex, &shape, &D2::rotation_identity(), &[]).unwrap();
        let coord = p.coordination();
        let a = p.consistency();
        let mut interior = 0;
        for (c, ai) in coord.iter().zip(&a) {
            assert!(*c <= 6);
            if *c == 6 {
                interior += 1;
                let want = mca_core::math::Sym2::new(1.0, 1.0, 0.0, 0.0);
                assert!((*ai - want).norm() < 1e-12, "{ai:?}");
            }
        }
        assert!(interior > 100);
    }

    #[test]
    fn materials_last_match_wins() {
        let l = Sc::new(1.0).unwrap();
        let p = SpecimenBuilder::new(&l, cube(10.0))
            .region(
                Shape::cuboid(Vector3::zeros(), Vector3::new(5.0, 10.0, 10.0)),
                1,
            )
            .region(Shape::ball(Vector3::new(2.5, 2.5, 2.5), 1.0), 2)
            .build()
            .unwrap();
        for (x, m) in p.positions.iter().zip(&p.materials) {
            let want = if (x - Vector3::new(2.5, 2.5, 2.5)).norm() <= 1.0 {
                2
            } else if x.x <= 5.0 {
                1
            } else {
                0
            };
            assert_eq!(*m, want, "{x:?}");
        }
        assert!(p.materials.contains(&2));
    }

    #[test]
    fn morton_order_is_local() {
        let l = Fcc::new(1.0).unwrap();
        let p = generate(&l, &cube(12.0), &D3::rotation_identity(), &[]).unwrap();
        // consecutive automata are close on average (a row-major order would jump a
        // whole plane every row)
        let mean: Real = p
            .positions
            .windows(2)
            .map(|w| (w[1] - w[0]).norm())
            .sum::<Real>()
            / (p.len() - 1) as Real;
        assert!(mean < 2.5, "{mean}");
        let span: Real =
            p.pairs.iter().map(|q| (q.j - q.i) as Real).sum::<Real>() / p.pairs.len() as Real;
        assert!(span < 0.2 * p.len() as Real, "{span}");
    }

    #[test]
    fn sparse_index_matches_dense() {
        // a thin diagonal rod: its bounding box is much larger than the rod, which
        // selects the sparse cell index; compare with the same rod along x (dense).
        let l = Sc::new(1.0).unwrap();
        let axis = Vector3::new(1.0, 1.0, 1.0).normalize();
        let rod = Shape::cylinder(Vector3::zeros(), Vector3::x(), 1.5, 40.5);
        let rot = nalgebra::Rotation3::rotation_between(&Vector3::x(), &axis).unwrap();
        let r = *rot.matrix();
        let tilted = rod.clone().transformed(r, Vector3::zeros());
        let a = SpecimenBuilder::new(&l, rod)
            .origin(Vector3::zeros())
            .build()
            .unwrap();
        let b = SpecimenBuilder::new(&l, tilted)
            .origin(Vector3::zeros())
            .orientation(r)
            .build()
            .unwrap();
        let grid_cells: Real = {
            let (lo, hi) = mca_core::math::bounds::<D3>(&b.positions).unwrap();
            (hi - lo).iter().map(|s| s / 1.001 + 1.0).product()
        };
        assert!(grid_cells > 8.0 * b.len() as Real + 4096.0);
        assert_eq!(a.len(), b.len());
        assert_eq!(a.pairs.len(), b.pairs.len());
    }

    #[test]
    fn errors() {
        let l = Sc::new(1.0).unwrap();
        let id = D3::rotation_identity();
        let half = Shape::half_space(Vector3::zeros(), Vector3::x());
        assert_eq!(
            generate(&l, &half, &id, &[]).unwrap_err(),
            LatticeError::UnboundedShape
        );
        let tiny = Shape::ball(Vector3::new(0.5, 0.5, 0.5), 0.1);
        let e = SpecimenBuilder::new(&l, tiny)
            .origin(Vector3::zeros())
            .build();
        assert!(matches!(e, Err(LatticeError::EmptySpecimen { .. })));
        let disjoint = Shape::intersection(vec![
            cube(1.0),
            Shape::ball(Vector3::new(5.0, 5.0, 5.0), 1.0),
        ]);
        assert!(matches!(
            generate(&l, &disjoint, &id, &[]),
            Err(LatticeError::EmptySpecimen { .. })
        ));
        let huge = cube(2000.0);
        assert!(matches!(
            generate(&l, &huge, &id, &[]),
            Err(LatticeError::TooManyAutomata { .. })
        ));
        assert!(matches!(
            generate(&l, &cube(3.0), &(id * 1.5), &[]),
            Err(LatticeError::InvalidOrientation { .. })
        ));
        assert!(matches!(
            generate(
                &l,
                &cube(3.0),
                &id,
                &[(Shape::ball(Vector3::zeros(), -1.0), 1)]
            ),
            Err(LatticeError::InvalidShape { .. })
        ));
        let long = Shape::cuboid(Vector3::zeros(), Vector3::new(3e6, 0.5, 0.5));
        assert!(matches!(
            generate(&l, &long, &id, &[]),
            Err(LatticeError::TooManyCells { axis: 0, .. })
        ));
    }

    #[test]
    fn thickness_is_recovered() {
        let sq = Square::new(3e-4, 7e-3).unwrap();
        assert!((thickness_of(&sq) - 7e-3).abs() < 1e-17);
        let hx = Hexagonal::new(3e-4, 7e-3).unwrap();
        assert!((thickness_of(&hx) - hx.thickness()).abs() < 1e-17);
        assert_eq!(thickness_of::<D3>(&Fcc::new(1.0).unwrap()), 1.0);
    }
}
