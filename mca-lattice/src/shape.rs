//! Specimen shapes: primitives and constructive-solid-geometry combinators.
//!
//! Shapes are closed point sets in the world frame, generic over the dimension; all
//! lengths are in m. In 2D a "ball" is a disc and a "cylinder" is a (possibly rotated)
//! rectangle, the 2D section of a bar.

use crate::error::LatticeError;
use crate::geom::{finite, map, orthonormality_error, rotate_inverse, rotated_bounds};
use mca_core::math::{Dim, Real, VectorSpace};

/// A region of space (closed: boundary points are inside).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape<D: Dim> {
    /// Axis-aligned box `lo <= x <= hi` component-wise, m (a rectangle in 2D).
    Box {
        /// Lower corner, m.
        lo: D::Vector,
        /// Upper corner, m.
        hi: D::Vector,
    },
    /// Ball `|x - centre| <= radius` (a sphere in 3D, a disc in 2D).
    Ball {
        /// Centre, m.
        centre: D::Vector,
        /// Radius, m.
        radius: Real,
    },
    /// Finite cylinder of the given axis: `|t| <= half_length` and `|x - c - t a| <= radius`
    /// with `t = (x - c) . a`. In 3D a bar or disc; in 2D the slab (rectangle) of
    /// half-width `radius` across and `half_length` along the axis.
    Cylinder {
        /// Centre of the axis segment, m.
        centre: D::Vector,
        /// Unit axis direction (dimensionless).
        axis: D::Vector,
        /// Radius (2D: half-width across the axis), m.
        radius: Real,
        /// Half length along the axis, m.
        half_length: Real,
    },
    /// Half space `(x - point) . normal <= 0` (the outward normal points away from it).
    HalfSpace {
        /// A point on the bounding plane (line in 2D), m.
        point: D::Vector,
        /// Outward normal (any non-zero length).
        normal: D::Vector,
    },
    /// Points inside any member.
    Union(Vec<Shape<D>>),
    /// Points inside every member.
    Intersection(Vec<Shape<D>>),
    /// Points inside the first shape and not inside the second (e.g. a plate with a hole).
    /// The removed shape is taken as open, so the cut surface belongs to the result.
    Difference(Box<Shape<D>>, Box<Shape<D>>),
    /// Rigid motion of a shape: the points `rotation y + translation` for `y` in `shape`
    /// (e.g. a rotated box).
    Transformed {
        /// The shape in its own frame.
        shape: Box<Shape<D>>,
        /// Proper orthonormal rotation from the shape frame to the world frame.
        rotation: D::Rotation,
        /// Translation, m.
        translation: D::Vector,
    },
}

impl<D: Dim> Shape<D> {
    /// Axis-aligned box between the corners `lo` and `hi`, m.
    pub fn cuboid(lo: D::Vector, hi: D::Vector) -> Self {
        Shape::Box { lo, hi }
    }

    /// Ball (sphere in 3D, disc in 2D) of `radius` (m) about `centre` (m).
    pub fn ball(centre: D::Vector, radius: Real) -> Self {
        Shape::Ball { centre, radius }
    }

    /// Cylinder (slab in 2D) about `centre` (m) along `axis` (normalised here),
    /// of `radius` and `half_length`, m.
    pub fn cylinder(centre: D::Vector, axis: D::Vector, radius: Real, half_length: Real) -> Self {
        let n = axis.norm();
        Shape::Cylinder {
            centre,
            axis: axis * (1.0 / n),
            radius,
            half_length,
        }
    }

    /// Half space `(x - point) . normal <= 0`; `point` in m, `normal` outward.
    pub fn half_space(point: D::Vector, normal: D::Vector) -> Self {
        Shape::HalfSpace { point, normal }
    }

    /// Union of the members.
    pub fn union(members: Vec<Shape<D>>) -> Self {
        Shape::Union(members)
    }

    /// Intersection of the members.
    pub fn intersection(members: Vec<Shape<D>>) -> Self {
        Shape::Intersection(members)
    }

    /// `self` without the points of `removed`.
    pub fn difference(self, removed: Shape<D>) -> Self {
        Shape::Difference(Box::new(self), Box::new(removed))
    }

    /// `self` moved rigidly: `x -> rotation x + translation` (translation in m).
    pub fn transformed(self, rotation: D::Rotation, translation: D::Vector) -> Self {
        Shape::Transformed {
            shape: Box::new(self),
            rotation,
            translation,
        }
    }

    /// True when the point `x` (m) is inside the closed shape.
    pub fn contains(&self, x: &D::Vector) -> bool {
        match self {
            Shape::Box { lo, hi } => (0..D::N).all(|k| {
                let c = D::component(x, k);
                c >= D::component(lo, k) && c <= D::component(hi, k)
            }),
            Shape::Ball { centre, radius } => (*x - *centre).norm_squared() <= radius * radius,
            Shape::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                let r = *x - *centre;
                let t = r.dot(axis);
                t.abs() <= *half_length && (r - *axis * t).norm_squared() <= radius * radius
            }
            Shape::HalfSpace { point, normal } => (*x - *point).dot(normal) <= 0.0,
            Shape::Union(members) => members.iter().any(|s| s.contains(x)),
            Shape::Intersection(members) => members.iter().all(|s| s.contains(x)),
            Shape::Difference(a, b) => a.contains(x) && !b.contains_open(x),
            Shape::Transformed {
                shape,
                rotation,
                translation,
            } => shape.contains(&rotate_inverse::<D>(rotation, &(*x - *translation))),
        }
    }

    /// True when `x` is in the interior (the boundary excluded), used for the removed
    /// part of a [`Shape::Difference`].
    fn contains_open(&self, x: &D::Vector) -> bool {
        match self {
            Shape::Box { lo, hi } => (0..D::N).all(|k| {
                let c = D::component(x, k);
                c > D::component(lo, k) && c < D::component(hi, k)
            }),
            Shape::Ball { centre, radius } => (*x - *centre).norm_squared() < radius * radius,
            Shape::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                let r = *x - *centre;
                let t = r.dot(axis);
                t.abs() < *half_length && (r - *axis * t).norm_squared() < radius * radius
            }
            Shape::HalfSpace { point, normal } => (*x - *point).dot(normal) < 0.0,
            Shape::Union(members) => members.iter().any(|s| s.contains_open(x)),
            Shape::Intersection(members) => members.iter().all(|s| s.contains_open(x)),
            Shape::Difference(a, b) => a.contains_open(x) && !b.contains(x),
            Shape::Transformed {
                shape,
                rotation,
                translation,
            } => shape.contains_open(&rotate_inverse::<D>(rotation, &(*x - *translation))),
        }
    }

    /// Axis-aligned bounding box `(lo, hi)`, m; `None` when the shape is unbounded.
    ///
    /// A half space is unbounded; an intersection is bounded when any member is (the
    /// box is the intersection of the members' boxes); a union only when all members
    /// are; a difference when its first shape is. The box may be empty (`lo > hi` in some
    /// component) for an empty intersection.
    pub fn bounds(&self) -> Option<(D::Vector, D::Vector)> {
        match self {
            Shape::Box { lo, hi } => Some((*lo, *hi)),
            Shape::Ball { centre, radius } => {
                let r = crate::geom::splat::<D>(*radius);
                Some((*centre - r, *centre + r))
            }
            Shape::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                // extent along e_k: half_length |a_k| + radius sqrt(1 - a_k^2)
                let e = map::<D>(axis, |_, a| {
                    half_length * a.abs() + radius * (1.0 - a * a).max(0.0).sqrt()
                });
                Some((*centre - e, *centre + e))
            }
            Shape::HalfSpace { .. } => None,
            Shape::Union(members) => {
                let mut acc: Option<(D::Vector, D::Vector)> = None;
                for m in members {
                    let (lo, hi) = m.bounds()?;
                    acc = Some(match acc {
                        None => (lo, hi),
                        Some((alo, ahi)) => (
                            map::<D>(&alo, |k, c| c.min(D::component(&lo, k))),
                            map::<D>(&ahi, |k, c| c.max(D::component(&hi, k))),
                        ),
                    });
                }
                acc
            }
            Shape::Intersection(members) => {
                let mut acc: Option<(D::Vector, D::Vector)> = None;
                for (lo, hi) in members.iter().filter_map(Shape::bounds) {
                    acc = Some(match acc {
                        None => (lo, hi),
                        Some((alo, ahi)) => (
                            map::<D>(&alo, |k, c| c.max(D::component(&lo, k))),
                            map::<D>(&ahi, |k, c| c.min(D::component(&hi, k))),
                        ),
                    });
                }
                acc
            }
            Shape::Difference(a, _) => a.bounds(),
            Shape::Transformed {
                shape,
                rotation,
                translation,
            } => {
                let (lo, hi) = shape.bounds()?;
                Some(rotated_bounds::<D>(rotation, translation, &lo, &hi))
            }
        }
    }

    /// Exact measure of the shape when it has a closed form, `None` otherwise:
    /// volume in 3D (m^3), area in 2D (m^2). Known for boxes, balls, cylinders and
    /// their rigid motions.
    pub fn volume(&self) -> Option<Real> {
        match self {
            Shape::Box { lo, hi } => Some(
                (0..D::N)
                    .map(|k| (D::component(hi, k) - D::component(lo, k)).max(0.0))
                    .product(),
            ),
            Shape::Ball { radius, .. } => Some(if D::N == 3 {
                4.0 / 3.0 * core::f64::consts::PI * radius.powi(3)
            } else {
                core::f64::consts::PI * radius * radius
            }),
            Shape::Cylinder {
                radius,
                half_length,
                ..
            } => Some(if D::N == 3 {
                core::f64::consts::PI * radius * radius * 2.0 * half_length
            } else {
                4.0 * radius * half_length
            }),
            Shape::Transformed { shape, .. } => shape.volume(),
            _ => None,
        }
    }

    /// Checks the parameters: finite coordinates, `lo <= hi`, non-negative radii and
    /// lengths, unit cylinder axes, non-zero half-space normals, orthonormal rotations,
    /// non-empty unions.
    ///
    /// # Errors
    /// [`LatticeError::InvalidShape`] naming the first offending parameter.
    pub fn validate(&self) -> Result<(), LatticeError> {
        let bad = |why: String| Err(LatticeError::InvalidShape { why });
        let nonneg = |what: &str, v: Real| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                bad(format!("{what} = {v} must be finite and >= 0"))
            }
        };
        let point = |what: &str, v: &D::Vector| {
            if finite::<D>(v) {
                Ok(())
            } else {
                bad(format!("{what} {v:?} is not finite"))
            }
        };
        match self {
            Shape::Box { lo, hi } => {
                point("box corner lo", lo)?;
                point("box corner hi", hi)?;
                if (0..D::N).any(|k| D::component(lo, k) > D::component(hi, k)) {
                    return bad(format!("box corner lo {lo:?} exceeds hi {hi:?}"));
                }
                Ok(())
            }
            Shape::Ball { centre, radius } => {
                point("ball centre", centre)?;
                nonneg("ball radius", *radius)
            }
            Shape::Cylinder {
                centre,
                axis,
                radius,
                half_length,
            } => {
                point("cylinder centre", centre)?;
                nonneg("cylinder radius", *radius)?;
                nonneg("cylinder half length", *half_length)?;
                let n = axis.norm();
                if !(n - 1.0).abs().le(&1e-9) {
                    return bad(format!("cylinder axis {axis:?} is not a unit vector"));
                }
                Ok(())
            }
            Shape::HalfSpace { point: p, normal } => {
                point("half-space point", p)?;
                let n = normal.norm();
                if !(n.is_finite() && n > 0.0) {
                    return bad(format!("half-space normal {normal:?} must be non-zero"));
                }
                Ok(())
            }
            Shape::Union(members) => {
                if members.is_empty() {
                    return bad("empty union".into());
                }
                members.iter().try_for_each(Shape::validate)
            }
            Shape::Intersection(members) => members.iter().try_for_each(Shape::validate),
            Shape::Difference(a, b) => {
                a.validate()?;
                b.validate()
            }
            Shape::Transformed {
                shape,
                rotation,
                translation,
            } => {
                point("translation", translation)?;
                let e = orthonormality_error::<D>(rotation);
                if !e.le(&1e-9) {
                    return bad(format!(
                        "rotation {rotation:?} is not orthonormal (error {e:e})"
                    ));
                }
                shape.validate()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mca_core::math::{D2, D3};
    use nalgebra::{Vector2, Vector3};

    fn v3(x: Real, y: Real, z: Real) -> Vector3<Real> {
        Vector3::new(x, y, z)
    }

    #[test]
    fn primitives_contain_and_bound() {
        let b: Shape<D3> = Shape::cuboid(v3(0.0, 0.0, 0.0), v3(1.0, 2.0, 3.0));
        assert!(b.contains(&v3(1.0, 2.0, 3.0)));
        assert!(!b.contains(&v3(1.0, 2.0, 3.0001)));
        assert_eq!(b.volume(), Some(6.0));
        let s: Shape<D3> = Shape::ball(v3(1.0, 0.0, 0.0), 0.5);
        assert!(s.contains(&v3(1.5, 0.0, 0.0)));
        assert!(!s.contains(&v3(1.4, 0.4, 0.0)));
        assert_eq!(s.bounds(), Some((v3(0.5, -0.5, -0.5), v3(1.5, 0.5, 0.5))));
        let disc: Shape<D2> = Shape::ball(Vector2::new(0.0, 0.0), 2.0);
        assert!((disc.volume().unwrap() - 4.0 * core::f64::consts::PI).abs() < 1e-14);
    }

    #[test]
    fn cylinder_bounds_are_tight() {
        let c: Shape<D3> = Shape::cylinder(v3(0.0, 0.0, 0.0), v3(0.0, 0.0, 2.0), 1.0, 3.0);
        let (lo, hi) = c.bounds().unwrap();
        assert!((lo - v3(-1.0, -1.0, -3.0)).norm() < 1e-15);
        assert!((hi - v3(1.0, 1.0, 3.0)).norm() < 1e-15);
        assert!(c.contains(&v3(0.6, 0.8, -3.0)));
        assert!(!c.contains(&v3(0.6, 0.81, 0.0)));
        // 2D: a rotated rectangle (slab)
        let a = Vector2::new(1.0, 1.0);
        let s: Shape<D2> = Shape::cylinder(Vector2::new(0.0, 0.0), a, 0.5, 2.0);
        let (lo, hi) = s.bounds().unwrap();
        let e = (2.0 + 0.5) / 2f64.sqrt();
        assert!((hi - Vector2::new(e, e)).norm() < 1e-14 && (lo + hi).norm() < 1e-14);
        assert!(s.contains(&(Vector2::new(1.0, 1.0) * (2.0 / 2f64.sqrt()))));
        assert!(!s.contains(&Vector2::new(0.5, -0.5)));
        assert_eq!(s.volume(), Some(4.0));
    }

    #[test]
    fn plate_with_hole_and_notch() {
        let plate: Shape<D2> = Shape::cuboid(Vector2::new(0.0, 0.0), Vector2::new(10.0, 4.0));
        let hole = Shape::ball(Vector2::new(5.0, 2.0), 1.0);
        let notch = Shape::intersection(vec![
            Shape::half_space(Vector2::new(0.0, 1.0), Vector2::new(0.0, 1.0)),
            Shape::half_space(Vector2::new(1.0, 0.0), Vector2::new(1.0, 0.0)),
        ]);
        assert_eq!(notch.bounds(), None);
        let s = plate.difference(Shape::union(vec![hole, notch]));
        assert!(s.contains(&Vector2::new(5.0, 0.5)));
        assert!(!s.contains(&Vector2::new(5.0, 2.5)));
        assert!(!s.contains(&Vector2::new(0.5, 0.5)));
        // the cut surface belongs to the specimen
        assert!(s.contains(&Vector2::new(5.0, 1.0)));
        assert!(s.contains(&Vector2::new(1.0, 0.5)));
        assert_eq!(
            s.bounds(),
            Some((Vector2::new(0.0, 0.0), Vector2::new(10.0, 4.0)))
        );
        assert!(s.validate().is_ok());
    }

    #[test]
    fn intersections_and_unions_bound() {
        let a: Shape<D3> = Shape::cuboid(v3(0.0, 0.0, 0.0), v3(2.0, 2.0, 2.0));
        let h = Shape::half_space(v3(1.0, 0.0, 0.0), v3(1.0, 0.0, 0.0));
        let i = Shape::intersection(vec![h.clone(), a.clone()]);
        assert_eq!(i.bounds(), Some((v3(0.0, 0.0, 0.0), v3(2.0, 2.0, 2.0))));
        assert!(i.contains(&v3(1.0, 1.0, 1.0)) && !i.contains(&v3(1.5, 1.0, 1.0)));
        assert_eq!(Shape::union(vec![a.clone(), h.clone()]).bounds(), None);
        let b = Shape::ball(v3(3.0, 0.0, 0.0), 1.0);
        let u = Shape::union(vec![a.clone(), b.clone()]);
        assert_eq!(u.bounds(), Some((v3(0.0, -1.0, -1.0), v3(4.0, 2.0, 2.0))));
        let ab = Shape::intersection(vec![a, b]);
        assert_eq!(ab.bounds(), Some((v3(2.0, 0.0, 0.0), v3(2.0, 1.0, 1.0))));
        assert_eq!(Shape::<D3>::intersection(vec![h.clone()]).bounds(), None);
        assert_eq!(Shape::Difference(Box::new(h), Box::new(u)).bounds(), None);
    }

    #[test]
    fn transformed_box() {
        let r = D3::rotation_from_degrees(&[30.0, 0.0, 0.0]).unwrap();
        let t = v3(1.0, 2.0, 3.0);
        let b: Shape<D3> = Shape::cuboid(v3(0.0, 0.0, 0.0), v3(2.0, 1.0, 1.0)).transformed(r, t);
        let y = v3(1.9, 0.9, 0.5);
        assert!(b.contains(&(r * y + t)));
        assert!(!b.contains(&(r * v3(2.1, 0.5, 0.5) + t)));
        let (lo, hi) = b.bounds().unwrap();
        for corner in [
            v3(0.0, 0.0, 0.0),
            v3(2.0, 1.0, 1.0),
            v3(2.0, 0.0, 1.0),
            v3(0.0, 1.0, 0.0),
        ] {
            let w = r * corner + t;
            for k in 0..3 {
                assert!(w[k] >= lo[k] - 1e-14 && w[k] <= hi[k] + 1e-14);
            }
        }
        assert!((b.volume().unwrap() - 2.0).abs() < 1e-15);
        assert!(b.validate().is_ok());
        let bad: Shape<D3> =
            Shape::cuboid(v3(0.0, 0.0, 0.0), v3(1.0, 1.0, 1.0)).transformed(r * 2.0, t);
        assert!(bad.validate().is_err());
    }

    #[test]
    fn validation_rejects_bad_parameters() {
        let o = v3(0.0, 0.0, 0.0);
        assert!(Shape::<D3>::cuboid(v3(1.0, 0.0, 0.0), o)
            .validate()
            .is_err());
        assert!(Shape::<D3>::ball(o, -1.0).validate().is_err());
        assert!(Shape::<D3>::ball(v3(Real::NAN, 0.0, 0.0), 1.0)
            .validate()
            .is_err());
        let c = Shape::<D3>::Cylinder {
            centre: o,
            axis: v3(1.0, 1.0, 0.0),
            radius: 1.0,
            half_length: 1.0,
        };
        assert!(c.validate().is_err());
        assert!(Shape::<D3>::half_space(o, o).validate().is_err());
        assert!(Shape::<D3>::union(vec![]).validate().is_err());
        assert!(Shape::<D3>::cylinder(o, v3(0.0, 3.0, 4.0), 1.0, 1.0)
            .validate()
            .is_ok());
    }
}
