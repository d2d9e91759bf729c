//! ParaView collections (`.pvd`): the time index of a series of `.vtu` frames,
//! rewritten atomically after every frame so that it always lists exactly the frames
//! on disk.

use crate::atomic;
use anyhow::Result;
use std::path::{Path, PathBuf};

/// One listed frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    /// Step of the frame.
    pub step: u64,
    /// Simulated time, s.
    pub time: f64,
    /// File, relative to the collection's folder.
    pub file: String,
}

/// A collection file and its entries.
#[derive(Clone, Debug)]
pub struct Collection {
    path: PathBuf,
    entries: Vec<Entry>,
}

impl Collection {
    /// An empty collection at `path` (nothing is written until the first frame).
    pub fn new(path: &Path) -> Self {
        Collection {
            path: path.to_path_buf(),
            entries: Vec::new(),
        }
    }

    /// The collection at `path` as it was written, keeping only the frames up to
    /// `step` (a restart continues after them); empty when there is no such file.
    pub fn resume(path: &Path, step: u64) -> Self {
        let mut c = Collection::new(path);
        if let Ok(text) = std::fs::read_to_string(path) {
            c.entries = parse(&text)
                .into_iter()
                .filter(|e| e.step <= step)
                .collect();
        }
        c
    }

    /// Lists a frame and rewrites the file.
    pub fn add(&mut self, step: u64, time: f64, file: &str) -> Result<()> {
        self.entries.retain(|e| e.step != step);
        self.entries.push(Entry {
            step,
            time,
            file: file.into(),
        });
        atomic::write(&self.path, self.text().as_bytes())
    }

    /// The XML text.
    pub fn text(&self) -> String {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" \
             byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for e in &self.entries {
            s.push_str(&format!(
                "    <DataSet timestep=\"{:e}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                e.time, e.file
            ));
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        s
    }
}

/// The step of a frame file named `..._<step>.vtu`.
fn step_of(file: &str) -> Option<u64> {
    let stem = file.strip_suffix(".vtu")?;
    stem.rsplit('_').next()?.parse().ok()
}

fn attribute<'a>(line: &'a str, name: &str) -> Option<&'a str> {
    let start = line.find(&format!(" {name}=\""))? + name.len() + 3;
    let len = line[start..].find('"')?;
    Some(&line[start..start + len])
}

/// The entries of a collection this module wrote.
fn parse(text: &str) -> Vec<Entry> {
    text.lines()
        .filter(|l| l.contains("<DataSet"))
        .filter_map(|l| {
            let file = attribute(l, "file")?;
            Some(Entry {
                step: step_of(file)?,
                time: attribute(l, "timestep")?.parse().ok()?,
                file: file.into(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_resume() {
        let dir = std::env::temp_dir().join(format!("mca-pvd-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("frames.pvd");
        let mut c = Collection::new(&path);
        c.add(0, 0.0, "frames/automata_000000000.vtu").unwrap();
        c.add(100, 1.25e-7, "frames/automata_000000100.vtu")
            .unwrap();
        c.add(200, 2.5e-7, "frames/automata_000000200.vtu").unwrap();
        let r = Collection::resume(&path, 100);
        assert_eq!(r.entries, &c.entries[..2]);
        assert_eq!(r.entries[1].time, 1.25e-7);
        std::fs::remove_dir_all(&dir).ok();
    }
}
