//! Where a running gateway says which serial port it holds and where it
//! serves, so that any `elastica` command given that port goes through
//! the gateway instead of failing on the port's lock: one small file per
//! `serve` process beside the virtual instruments' entries, removed when
//! it stops; an entry whose process is gone is ignored.

use std::path::PathBuf;

fn dir() -> PathBuf {
    crate::device::registry::dir()
}

/// A running gateway's entry; removed when dropped.
pub struct Entry(PathBuf);

impl Drop for Entry {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// Registers this process as the gateway holding `port`, serving HTTP at
/// `url` and MT-SICS at `sics` (best effort).
pub fn register(port: &str, url: &str, sics: &str) -> Option<Entry> {
    let d = dir();
    std::fs::create_dir_all(&d).ok()?;
    let path = d.join(format!("gateway-{}", std::process::id()));
    std::fs::write(&path, format!("{port}\n{url}\n{sics}\n")).ok()?;
    Some(Entry(path))
}

/// The URL of the gateway holding `port`, if one runs.
pub fn holding(port: &str) -> Option<String> {
    held(port).map(|h| h.0)
}

/// The MT-SICS address of the gateway holding `port`, if one runs.
pub fn sics_of(port: &str) -> Option<String> {
    held(port).map(|h| h.1)
}

/// The HTTP URL and MT-SICS address of the gateway holding `port`.
fn held(port: &str) -> Option<(String, String)> {
    let want = std::fs::canonicalize(port).ok();
    for e in std::fs::read_dir(dir()).ok()?.flatten() {
        let name = e.file_name();
        let Some(pid) = name.to_str().and_then(|n| n.strip_prefix("gateway-")) else {
            continue;
        };
        if !std::path::Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(e.path()) else {
            continue;
        };
        let mut l = text.lines();
        let (Some(p), Some(url), Some(sics)) = (l.next(), l.next(), l.next()) else {
            continue;
        };
        let same = p == port || (want.is_some() && std::fs::canonicalize(p).ok() == want);
        // A gateway that no longer accepts connections (stopping, its
        // port since handed to another device) holds nothing.
        if same && accepts(url) {
            return Some((url.to_string(), sics.to_string()));
        }
    }
    None
}

/// Whether the HTTP address `url` (`http://host:port`) accepts a TCP
/// connection within a short wait.
fn accepts(url: &str) -> bool {
    use std::net::ToSocketAddrs;
    let host = url.strip_prefix("http://").unwrap_or(url);
    let host = host.split('/').next().unwrap_or(host);
    let Ok(mut addrs) = host.to_socket_addrs() else {
        return false;
    };
    addrs.any(|a| {
        std::net::TcpStream::connect_timeout(&a, std::time::Duration::from_millis(300)).is_ok()
    })
}
