//! Where running virtual instruments say which pty they are on, so that
//! `elastica ports` lists them beside the real ports: one small file per
//! `sim-device` process in a directory of the user's runtime area
//! (`$XDG_RUNTIME_DIR/elastica`, else the temporary directory), removed
//! when the device stops; an entry whose process is gone is ignored.

use std::path::PathBuf;

/// The directory of the entries (the gateways' too).
pub fn dir() -> PathBuf {
    let base = std::env::var_os("XDG_RUNTIME_DIR")
        .map(PathBuf::from)
        .filter(|p| p.is_dir())
        .unwrap_or_else(std::env::temp_dir);
    base.join("elastica-virtual")
}

/// A running virtual instrument's entry; removed when dropped.
pub struct Entry(PathBuf);

impl Drop for Entry {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Registers this process's virtual instrument on `pty`, running
/// `scenario` (best effort: `None` when the directory cannot be written).
pub fn register(pty: &str, scenario: &str) -> Option<Entry> {
    let d = dir();
    std::fs::create_dir_all(&d).ok()?;
    let path = d.join(format!("{}", std::process::id()));
    std::fs::write(&path, format!("{pty}\n{scenario}\n")).ok()?;
    Some(Entry(path))
}

/// The virtual instruments running now: (pty, scenario, pid).
pub fn running() -> Vec<(String, String, u32)> {
    let Ok(rd) = std::fs::read_dir(dir()) else {
        return Vec::new();
    };
    let mut v: Vec<(String, String, u32)> = rd
        .flatten()
        .filter_map(|e| {
            let pid: u32 = e.file_name().to_str()?.parse().ok()?;
            // A process that is gone left its entry: ignored.
            if !std::path::Path::new(&format!("/proc/{pid}")).exists() {
                return None;
            }
            let text = std::fs::read_to_string(e.path()).ok()?;
            let mut l = text.lines();
            let (pty, scenario) = (l.next()?.to_string(), l.next()?.to_string());
            std::path::Path::new(&pty)
                .exists()
                .then_some((pty, scenario, pid))
        })
        .collect();
    v.sort();
    v
}
