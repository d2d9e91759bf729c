//! Boundary conditions on groups of automata: prescribed velocity components and
//! prescribed forces, with time profiles.

use crate::math::Real;
use serde::{Deserialize, Serialize};

/// A scalar function of time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Profile {
    /// The same value at all times.
    Constant(Real),
    /// Piecewise linear through `(t, value)` points, constant before the first and after
    /// the last point (load-unload cycles).
    Table(Vec<[Real; 2]>),
}

impl Profile {
    /// Value at time `t` (s).
    pub fn at(&self, t: Real) -> Real {
        match self {
            Profile::Constant(v) => *v,
            Profile::Table(pts) => {
                let Some(first) = pts.first() else {
                    return 0.0;
                };
                if t <= first[0] {
                    return first[1];
                }
                for w in pts.windows(2) {
                    let ([t0, v0], [t1, v1]) = (w[0], w[1]);
                    if t <= t1 {
                        if t1 <= t0 {
                            return v1;
                        }
                        return v0 + (v1 - v0) * (t - t0) / (t1 - t0);
                    }
                }
                pts[pts.len() - 1][1]
            }
        }
    }

    /// Checks that table times are finite and non-decreasing and values finite.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Profile::Constant(v) if !v.is_finite() => Err(format!("value {v} is not finite")),
            Profile::Constant(_) => Ok(()),
            Profile::Table(pts) => {
                if pts.is_empty() {
                    return Err("a table needs at least one [time, value] point".into());
                }
                for w in pts.windows(2) {
                    if w[1][0] < w[0][0] {
                        return Err(format!(
                            "table times must not decrease ({} after {})",
                            w[1][0], w[0][0]
                        ));
                    }
                }
                if pts.iter().flatten().any(|v| !v.is_finite()) {
                    return Err("table entries must be finite".into());
                }
                Ok(())
            }
        }
    }
}

/// Prescribed velocity of some components for a group; other components stay free.
#[derive(Clone, Debug)]
pub struct VelocityBc {
    /// Name of the group (for outputs).
    pub name: String,
    /// Automata of the group.
    pub group: Vec<u32>,
    /// Per component: the prescribed velocity (m/s), or `None` for free.
    pub components: Vec<Option<Profile>>,
    /// Hold the rotation of the group's automata at zero.
    pub fix_rotation: bool,
}

/// Prescribed total force (N) on a group, shared equally by its automata.
#[derive(Clone, Debug)]
pub struct ForceBc {
    /// Name of the group (for outputs).
    pub name: String,
    /// Automata of the group.
    pub group: Vec<u32>,
    /// Per component: total force on the group, N.
    pub components: Vec<Option<Profile>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_interpolates_and_clamps() {
        let p = Profile::Table(vec![[0.0, 0.0], [1.0, 2.0], [3.0, -2.0]]);
        assert_eq!(p.at(-1.0), 0.0);
        assert_eq!(p.at(0.5), 1.0);
        assert_eq!(p.at(2.0), 0.0);
        assert_eq!(p.at(9.0), -2.0);
        assert!(p.validate().is_ok());
        assert!(Profile::Table(vec![[1.0, 0.0], [0.0, 1.0]])
            .validate()
            .is_err());
    }
}
