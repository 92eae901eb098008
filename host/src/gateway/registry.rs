//! Where a running gateway says which serial port it holds and where it
//! serves, so that any `elastica` command given that port goes through
//! the gateway instead of failing on the port's lock: one small file per
//! `serve` process beside the virtual instruments' entries, removed when
//! it stops; an entry whose process is gone is ignored. The entry also
//! holds the secret of the gateway's frame relay, and is readable by its
//! owner only: a command of the same user finds it, a web page or another
//! user does not.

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
/// `url` and MT-SICS at `sics`, its relay behind `secret` (best effort;
/// the file is its owner's only).
pub fn register(port: &str, url: &str, sics: &str, secret: &str) -> Option<Entry> {
    use std::io::Write;
    use std::os::unix::fs::OpenOptionsExt;
    let d = dir();
    std::fs::create_dir_all(&d).ok()?;
    let path = d.join(format!("gateway-{}", std::process::id()));
    let _ = std::fs::remove_file(&path);
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(&path)
        .ok()?;
    f.write_all(format!("{port}\n{url}\n{sics}\n{secret}\n").as_bytes())
        .ok()?;
    Some(Entry(path))
}

/// The relay secret of the running gateway serving HTTP at `url`, if
/// this user can read its entry.
pub fn secret_for(url: &str) -> Option<String> {
    let url = url.trim_end_matches('/');
    entries().find_map(|l| (l.get(1)? == url).then(|| l.get(3).cloned()).flatten())
}

/// The lines of every entry of a running gateway.
fn entries() -> impl Iterator<Item = Vec<String>> {
    std::fs::read_dir(dir())
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name();
            let pid = name.to_str()?.strip_prefix("gateway-")?.to_string();
            if !std::path::Path::new(&format!("/proc/{pid}")).exists() {
                return None;
            }
            let text = std::fs::read_to_string(e.path()).ok()?;
            Some(text.lines().map(String::from).collect())
        })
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
    entries().find_map(|l| {
        let (p, url, sics) = (l.first()?, l.get(1)?, l.get(2)?);
        let same = p == port || (want.is_some() && std::fs::canonicalize(p).ok() == want);
        // A gateway that no longer accepts connections (stopping, its
        // port since handed to another device) holds nothing.
        (same && accepts(url)).then(|| (url.clone(), sics.clone()))
    })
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
