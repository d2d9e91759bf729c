//! Extended XYZ for OVITO (and ASE): frames appended to one file, each a count line, a
//! comment line with `Properties=...`, `Time=` and `Step=`, and one line per automaton.
//!
//! A frame is formatted in memory and appended with one write, then synced, so a crash
//! can at worst leave a torn last frame, which a restart cuts away
//! ([`XyzFile::resume`]).

use super::frame::Frame;
use crate::atomic;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The column layout of every frame.
const PROPERTIES: &str = "species:S:1:pos:R:3:id:I:1:material:I:1:radius:R:1:velo:R:3:\
displacement:R:3:stress:R:6:mean_stress:R:1:von_mises:R:1:plastic_strain:R:1:damage:I:1";

/// An extended-XYZ file that frames are appended to.
#[derive(Clone, Debug)]
pub struct XyzFile {
    path: PathBuf,
    species: Vec<String>,
}

impl XyzFile {
    /// A new file (any old one is replaced at the first frame). `materials` names the
    /// species column (spaces become `_`).
    pub fn new(path: &Path, materials: &[String]) -> Result<Self> {
        if path.exists() {
            std::fs::remove_file(path)
                .with_context(|| format!("cannot replace {}", path.display()))?;
        }
        Ok(Self::resume_unchecked(path, materials))
    }

    fn resume_unchecked(path: &Path, materials: &[String]) -> Self {
        XyzFile {
            path: path.to_path_buf(),
            species: materials
                .iter()
                .map(|m| {
                    let s: String = m
                        .chars()
                        .map(|c| if c.is_whitespace() { '_' } else { c })
                        .collect();
                    if s.is_empty() {
                        "material".into()
                    } else {
                        s
                    }
                })
                .collect(),
        }
    }

    /// The file as it was written, cut after the last complete frame with a step up
    /// to `step` (a restart continues after it).
    pub fn resume(path: &Path, materials: &[String], step: u64) -> Result<Self> {
        if let Ok(text) = std::fs::read_to_string(path) {
            let keep = complete_frames_up_to(&text, step);
            atomic::write(path, &text.as_bytes()[..keep])?;
        }
        Ok(Self::resume_unchecked(path, materials))
    }

    /// Appends a frame.
    pub fn append(&self, f: &Frame) -> Result<()> {
        let mut s = String::with_capacity(64 + f.len() * 300);
        let _ = writeln!(s, "{}", f.len());
        let _ = writeln!(
            s,
            "Properties={PROPERTIES} Time={:e} Step={} pbc=\"F F F\"",
            f.time, f.step
        );
        for i in 0..f.len() {
            let m = f.material[i] as usize;
            let name = self.species.get(m).map_or("material", String::as_str);
            let p = f.pos[i];
            let v = f.velocity[i];
            let u = f.displacement[i];
            let t = f.stress[i];
            let _ = writeln!(
                s,
                "{name} {:e} {:e} {:e} {i} {m} {:e} {:e} {:e} {:e} {:e} {:e} {:e} \
                 {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {:e} {}",
                p[0],
                p[1],
                p[2],
                f.radius,
                v[0],
                v[1],
                v[2],
                u[0],
                u[1],
                u[2],
                t[0],
                t[1],
                t[2],
                t[3],
                t[4],
                t[5],
                f.mean_stress[i],
                f.von_mises[i],
                f.plastic_strain[i],
                f.damage[i]
            );
        }
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)
            .with_context(|| format!("cannot open {}", self.path.display()))?;
        file.write_all(s.as_bytes())
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        file.sync_data().ok();
        Ok(())
    }
}

/// Byte length of the complete frames at the start of `text` whose step is at most
/// `step`.
fn complete_frames_up_to(text: &str, step: u64) -> usize {
    let mut pos = 0;
    let mut keep = 0;
    let bytes = text.len();
    loop {
        let mut lines = text[pos..].split_inclusive('\n');
        let Some(count) = lines.next() else { break };
        let Ok(n) = count.trim().parse::<usize>() else {
            break;
        };
        let Some(comment) = lines.next() else { break };
        let frame_step = comment
            .split_whitespace()
            .find_map(|w| w.strip_prefix("Step="))
            .and_then(|s| s.parse::<u64>().ok());
        let mut end = pos + count.len() + comment.len();
        let mut complete = comment.ends_with('\n');
        for _ in 0..n {
            match lines.next() {
                Some(l) if l.ends_with('\n') => end += l.len(),
                _ => {
                    complete = false;
                    break;
                }
            }
        }
        if !complete || frame_step.is_none_or(|s| s > step) {
            break;
        }
        pos = end;
        keep = end;
        if pos >= bytes {
            break;
        }
    }
    keep
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resume_cuts_later_and_torn_frames() {
        let text =
            "1\nProperties=x Step=0\na 1\n1\nProperties=x Step=10\na 2\n1\nProperties=x Step=20\na";
        let second = text.find("1\nProperties=x Step=10").unwrap();
        let third = text.find("1\nProperties=x Step=20").unwrap();
        assert_eq!(complete_frames_up_to(text, 100), third);
        assert_eq!(complete_frames_up_to(text, 10), third);
        assert_eq!(complete_frames_up_to(text, 5), second);
    }
}
