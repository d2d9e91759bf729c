//! Lattice selection by name (`sc`, `fcc`, `hcp`, `square`, `hex`), for input files.

use crate::error::LatticeError;
use crate::{Fcc, Hcp, Hexagonal, Sc, Square};
use core::fmt;
use core::str::FromStr;
use mca_core::lattice::Lattice;
use mca_core::math::{Real, D2, D3};
use serde::{Deserialize, Serialize};

/// The lattices of this crate, named as in outputs and input files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LatticeKind {
    /// Simple cubic, 3D ([`Sc`]).
    #[serde(rename = "sc")]
    Sc,
    /// Face-centred cubic, 3D ([`Fcc`]).
    #[serde(rename = "fcc")]
    Fcc,
    /// Hexagonal close-packed with ideal `c/a`, 3D ([`Hcp`]).
    #[serde(rename = "hcp")]
    Hcp,
    /// Square, 2D ([`Square`]).
    #[serde(rename = "square")]
    Square,
    /// Triangular lattice with hexagonal cells, 2D ([`Hexagonal`]).
    #[serde(rename = "hex")]
    Hex,
}

impl LatticeKind {
    /// All lattices, 3D first.
    pub const ALL: [LatticeKind; 5] = [
        LatticeKind::Sc,
        LatticeKind::Fcc,
        LatticeKind::Hcp,
        LatticeKind::Square,
        LatticeKind::Hex,
    ];

    /// Name: `sc`, `fcc`, `hcp`, `square` or `hex`.
    pub fn name(self) -> &'static str {
        match self {
            LatticeKind::Sc => "sc",
            LatticeKind::Fcc => "fcc",
            LatticeKind::Hcp => "hcp",
            LatticeKind::Square => "square",
            LatticeKind::Hex => "hex",
        }
    }

    /// Spatial dimension of the lattice (2 or 3).
    pub fn dimension(self) -> usize {
        match self {
            LatticeKind::Sc | LatticeKind::Fcc | LatticeKind::Hcp => 3,
            LatticeKind::Square | LatticeKind::Hex => 2,
        }
    }

    /// Number of nearest neighbours of an interior site.
    pub fn coordination(self) -> usize {
        match self {
            LatticeKind::Sc => 6,
            LatticeKind::Fcc | LatticeKind::Hcp => 12,
            LatticeKind::Square => 4,
            LatticeKind::Hex => 6,
        }
    }

    /// The 3D lattice of spacing `d` (m).
    ///
    /// # Errors
    /// [`LatticeError::WrongDimension`] for a 2D kind, [`LatticeError::InvalidSpacing`]
    /// for a bad `d`.
    pub fn build_3d(self, d: Real) -> Result<Box<dyn Lattice<D3>>, LatticeError> {
        Ok(match self {
            LatticeKind::Sc => Box::new(Sc::new(d)?),
            LatticeKind::Fcc => Box::new(Fcc::new(d)?),
            LatticeKind::Hcp => Box::new(Hcp::new(d)?),
            LatticeKind::Square | LatticeKind::Hex => {
                return Err(LatticeError::WrongDimension {
                    lattice: self.name(),
                    lattice_dim: 2,
                    wanted_dim: 3,
                })
            }
        })
    }

    /// The 2D lattice of spacing `d` and thickness `h` (both m).
    ///
    /// # Errors
    /// [`LatticeError::WrongDimension`] for a 3D kind, [`LatticeError::InvalidSpacing`]
    /// or [`LatticeError::InvalidThickness`] for bad values.
    pub fn build_2d(self, d: Real, h: Real) -> Result<Box<dyn Lattice<D2>>, LatticeError> {
        Ok(match self {
            LatticeKind::Square => Box::new(Square::new(d, h)?),
            LatticeKind::Hex => Box::new(Hexagonal::new(d, h)?),
            LatticeKind::Sc | LatticeKind::Fcc | LatticeKind::Hcp => {
                return Err(LatticeError::WrongDimension {
                    lattice: self.name(),
                    lattice_dim: 3,
                    wanted_dim: 2,
                })
            }
        })
    }
}

impl fmt::Display for LatticeKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LatticeKind {
    type Err = LatticeError;

    /// Parses `sc`, `fcc`, `hcp`, `square` or `hex` (also `hexagonal`, `triangular`),
    /// ignoring ASCII case.
    fn from_str(s: &str) -> Result<Self, LatticeError> {
        let t = s.trim().to_ascii_lowercase();
        Ok(match t.as_str() {
            "sc" => LatticeKind::Sc,
            "fcc" => LatticeKind::Fcc,
            "hcp" => LatticeKind::Hcp,
            "square" => LatticeKind::Square,
            "hex" | "hexagonal" | "triangular" => LatticeKind::Hex,
            _ => {
                return Err(LatticeError::UnknownLattice {
                    name: s.to_string(),
                })
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for k in LatticeKind::ALL {
            assert_eq!(k.name().parse::<LatticeKind>().unwrap(), k);
            assert_eq!(k.to_string(), k.name());
            if k.dimension() == 3 {
                let l = k.build_3d(1e-3).unwrap();
                assert_eq!(l.name(), k.name());
                assert_eq!(l.coordination(), k.coordination());
                assert!(k.build_2d(1e-3, 1e-3).is_err());
            } else {
                let l = k.build_2d(1e-3, 2e-3).unwrap();
                assert_eq!(l.name(), k.name());
                assert_eq!(l.coordination(), k.coordination());
                assert!(matches!(
                    k.build_3d(1e-3),
                    Err(LatticeError::WrongDimension { .. })
                ));
            }
        }
        assert_eq!(
            "Hexagonal".parse::<LatticeKind>().unwrap(),
            LatticeKind::Hex
        );
        assert!(matches!(
            "bcc".parse::<LatticeKind>(),
            Err(LatticeError::UnknownLattice { .. })
        ));
        assert!(LatticeKind::Fcc.build_3d(0.0).is_err());
    }
}
