//! `mca new KIND`: starter scenes, the bundled examples.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// The starter scenes.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum Kind {
    /// Uniaxial tension of a 3D FCC bar (elastic).
    #[value(name = "tension-3d")]
    Tension3d,
    /// Uniaxial compression of a 3D FCC bar (elastic).
    #[value(name = "compression-3d")]
    Compression3d,
    /// Uniaxial tension of a 2D hexagonal plate (plane stress).
    #[value(name = "tension-2d")]
    Tension2d,
    /// Simple shear of a 2D hexagonal plate.
    #[value(name = "shear-2d")]
    Shear2d,
    /// The seed paper's elastic-plastic loading-unloading test (3D FCC).
    #[value(name = "plastic-tension-3d")]
    PlasticTension3d,
    /// A 2D hexagonal plate with a hole pulled past first yield (plane stress plasticity).
    #[value(name = "plastic-hole-2d")]
    PlasticHole2d,
}

impl Kind {
    fn text(self) -> &'static str {
        match self {
            Kind::Tension3d => include_str!("../../examples/tension-3d-fcc.toml"),
            Kind::Compression3d => include_str!("../../examples/compression-3d-fcc.toml"),
            Kind::Tension2d => include_str!("../../examples/tension-2d-hex.toml"),
            Kind::Shear2d => include_str!("../../examples/shear-2d-hex.toml"),
            Kind::PlasticTension3d => include_str!("../../examples/seed-plastic-3d-fcc.toml"),
            Kind::PlasticHole2d => include_str!("../../examples/plastic-hole-2d-hex.toml"),
        }
    }

    fn file_name(self) -> &'static str {
        match self {
            Kind::Tension3d => "tension-3d.toml",
            Kind::Compression3d => "compression-3d.toml",
            Kind::Tension2d => "tension-2d.toml",
            Kind::Shear2d => "shear-2d.toml",
            Kind::PlasticTension3d => "plastic-tension-3d.toml",
            Kind::PlasticHole2d => "plastic-hole-2d.toml",
        }
    }
}

/// Writes the starter scene of `kind` to `out` (default: `<kind>.toml` here); refuses to
/// overwrite a file.
pub fn write(kind: Kind, out: Option<&Path>) -> Result<()> {
    let path = out.map_or_else(|| PathBuf::from(kind.file_name()), Path::to_path_buf);
    if path.exists() {
        bail!(
            "{} exists; give another name with --out or remove it",
            path.display()
        );
    }
    std::fs::write(&path, kind.text())
        .with_context(|| format!("cannot write {}", path.display()))?;
    println!(
        "wrote {}; run it with: mca run {}",
        path.display(),
        path.display()
    );
    Ok(())
}
