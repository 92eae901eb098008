//! Who may do what through the gateway, checked before any route runs:
//!
//! - **Host.** The `Host` header names the address served: an IP address
//!   literal with the listener's port, `localhost` on the loopback, or a
//!   `--server-name` beyond it; any other name is refused (a page that
//!   rebinds its own name to this machine's address gets nothing).
//! - **Changes.** A request that is not a GET carries `Content-Type:
//!   application/json` (or `application/octet-stream`, a frame) or an
//!   `X-Elastica-Client` header, either of which makes a browser ask first
//!   (a CORS preflight, which the gateway never grants), and an `Origin`,
//!   if any, that is the page's own: so no other web page can weigh, tare
//!   or configure.
//! - **Roles.** On the loopback every client may read, operate and
//!   configure, but the raw frame relay (`/api/frame`, `/api/frames`)
//!   needs the secret of the gateway's registry entry, readable by its
//!   owner only (`X-Elastica-Secret`). Beyond it (`--listen`) each token
//!   has a [`Role`]: read (GETs), operate (zero, tare, clear the tare,
//!   home) or configure (the configuration, the calibration, Reset); a
//!   relayed frame needs the role of the request it carries.

use elastica_proto::Message;
use subtle::ConstantTimeEq;

/// What a client may do, each role including the ones before it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Role {
    /// Read: readings, status, the configuration's values.
    Read,
    /// Operate: zero, tare, clear the tare, home.
    Operate,
    /// Configure: set the configuration and the calibration, restart.
    Configure,
}

impl Role {
    /// Its name, as in a token file and the errors.
    pub fn name(self) -> &'static str {
        match self {
            Role::Read => "read",
            Role::Operate => "operate",
            Role::Configure => "configure",
        }
    }

    /// The role a binary request needs.
    pub fn of(msg: &Message) -> Role {
        match msg {
            Message::Identify
            | Message::GetConfig { .. }
            | Message::StreamStart { .. }
            | Message::StreamStop
            | Message::Status
            | Message::ReadCalibration
            | Message::SelfTest
            | Message::LinkStats
            | Message::Build
            | Message::GetZero => Role::Read,
            Message::Zero
            | Message::Tare
            | Message::ClearTare
            | Message::ZeroNow
            | Message::TareNow
            | Message::PresetTare { .. }
            | Message::Home => Role::Operate,
            _ => Role::Configure,
        }
    }
}

/// The shortest token accepted (characters).
pub const MIN_TOKEN_LEN: usize = 16;

/// The fewest different characters a token must have: a token of one
/// repeated letter, or of a short pattern, is refused.
pub const MIN_TOKEN_DISTINCT: usize = 8;

/// Why `t` cannot be a token, if it cannot.
pub fn weak_token(t: &str) -> Option<String> {
    if t.len() < MIN_TOKEN_LEN {
        return Some(format!(
            "a token has at least {MIN_TOKEN_LEN} characters ({} here)",
            t.len()
        ));
    }
    if !t.bytes().all(|b| b.is_ascii_graphic()) {
        return Some("a token is printable ASCII with no spaces".into());
    }
    let mut seen = [false; 128];
    for b in t.bytes() {
        seen[usize::from(b & 0x7F)] = true;
    }
    let distinct = seen.iter().filter(|&&s| s).count();
    if distinct < MIN_TOKEN_DISTINCT {
        return Some(format!(
            "a token has at least {MIN_TOKEN_DISTINCT} different characters ({distinct} here): a repeated letter or pattern is guessed at once"
        ));
    }
    None
}

/// The tokens of a `--listen` address, each with its role.
#[derive(Debug, Clone, Default)]
pub struct Tokens(Vec<(Role, String)>);

impl Tokens {
    /// From a token file: one token a line, `ROLE TOKEN` (read, operate or
    /// configure) or a bare `TOKEN` (configure); blank lines and `#`
    /// comments skipped.
    pub fn parse(text: &str) -> Result<Tokens, String> {
        let mut v = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let mut words = line.split_whitespace();
            let (role, token) = match (words.next(), words.next(), words.next()) {
                (Some(t), None, None) => (Role::Configure, t),
                (Some(r), Some(t), None) => {
                    let role = [Role::Read, Role::Operate, Role::Configure]
                        .into_iter()
                        .find(|x| x.name() == r)
                        .ok_or_else(|| {
                            format!(
                                "line {}: {r:?} is no role (read, operate or configure)",
                                i + 1
                            )
                        })?;
                    (role, t)
                }
                _ => return Err(format!("line {}: ROLE TOKEN, or TOKEN", i + 1)),
            };
            if let Some(why) = weak_token(token) {
                return Err(format!("line {}: {why}", i + 1));
            }
            v.push((role, token.to_string()));
        }
        if v.is_empty() {
            return Err("no token in it".into());
        }
        Ok(Tokens(v))
    }

    /// One random token for each role, from `random` (48 bytes).
    pub fn generated(random: &[u8; 48]) -> Tokens {
        let roles = [Role::Configure, Role::Operate, Role::Read];
        Tokens(
            roles
                .iter()
                .zip(random.chunks(16))
                .map(|(r, b)| (*r, super::wire::to_hex(b)))
                .collect(),
        )
    }

    /// Each role and its token.
    pub fn each(&self) -> impl Iterator<Item = (Role, &str)> {
        self.0.iter().map(|(r, t)| (*r, t.as_str()))
    }

    /// The role of `presented`, compared with every token in constant
    /// time (no early end on a match or a mismatch).
    pub fn role_of(&self, presented: &str) -> Option<Role> {
        let mut found = None;
        for (role, t) in &self.0 {
            if bool::from(t.as_bytes().ct_eq(presented.as_bytes())) {
                found = found.max(Some(*role));
            }
        }
        found
    }
}

/// Whether `presented` is `secret`, in constant time.
pub fn same_secret(secret: &str, presented: &str) -> bool {
    bool::from(secret.as_bytes().ct_eq(presented.as_bytes()))
}

/// Who a listener serves.
#[derive(Debug, Clone)]
pub enum Audience {
    /// The loopback: every role, the relay with the registry's secret.
    Local {
        /// The relay's secret.
        secret: String,
    },
    /// Beyond the loopback: the token's role.
    Remote {
        /// The tokens.
        tokens: Tokens,
        /// Whether GETs need no token.
        public_read: bool,
    },
}

/// A listener's rules.
#[derive(Debug, Clone)]
pub struct Access {
    /// Its port (the Host header's, when it has one).
    pub port: u16,
    /// The names besides IP literals the Host header may give.
    pub names: Vec<String>,
    /// Who it serves.
    pub audience: Audience,
}

/// A refusal: the HTTP status, a kind and a sentence.
#[derive(Debug, Clone, PartialEq)]
pub struct Refused {
    /// HTTP status code.
    pub status: u16,
    /// Machine-readable kind.
    pub kind: &'static str,
    /// One line for a person.
    pub message: String,
}

fn refused(status: u16, kind: &'static str, message: impl Into<String>) -> Refused {
    Refused {
        status,
        kind,
        message: message.into(),
    }
}

/// What the checks read of a request.
#[derive(Debug, Clone, Copy, Default)]
pub struct Request<'a> {
    /// Whether it is a GET (or HEAD).
    pub read_only: bool,
    /// The path.
    pub path: &'a str,
    /// The headers the rules look at (absent: `None`).
    pub host: Option<&'a str>,
    /// `Origin`.
    pub origin: Option<&'a str>,
    /// `Content-Type`.
    pub content_type: Option<&'a str>,
    /// `X-Elastica-Client`.
    pub client: Option<&'a str>,
    /// `X-Elastica-Secret`.
    pub secret: Option<&'a str>,
    /// The bearer token of `Authorization`.
    pub bearer: Option<&'a str>,
}

/// Whether `path` is the raw frame relay.
pub fn is_relay(path: &str) -> bool {
    path == "/api/frame" || path == "/api/frames"
}

impl Access {
    /// The loopback listener on `port`, its relay behind `secret`.
    pub fn local(port: u16, secret: String) -> Access {
        Access {
            port,
            names: vec!["localhost".into()],
            audience: Audience::Local { secret },
        }
    }

    /// Whether `host` (a Host header) names this listener.
    fn host_ok(&self, host: &str) -> bool {
        let host = host.trim().to_ascii_lowercase();
        // "[::1]:8421", "127.0.0.1:8421", "name:8421", or without a port.
        let (name, port) = match host.rsplit_once(':') {
            Some((n, p)) if !n.ends_with(':') && (n.starts_with('[') || !n.contains(':')) => {
                (n.to_string(), Some(p))
            }
            _ => (host.clone(), None),
        };
        if let Some(p) = port
            && p.parse::<u16>().ok() != Some(self.port)
        {
            return false;
        }
        let bare = name.trim_start_matches('[').trim_end_matches(']');
        let ip = bare.parse::<std::net::IpAddr>();
        match (&self.audience, ip) {
            (Audience::Local { .. }, Ok(ip)) => ip.is_loopback(),
            (Audience::Remote { .. }, Ok(_)) => true,
            (_, Err(_)) => self.names.iter().any(|n| n.eq_ignore_ascii_case(bare)),
        }
    }

    /// The role `r` is granted, or why it is refused. The role is what
    /// the client may do; a route that needs more refuses it itself
    /// ([`needs`]).
    pub fn check(&self, r: &Request<'_>) -> Result<Role, Refused> {
        match r.host {
            Some(h) if self.host_ok(h) => {}
            Some(h) => {
                return Err(refused(
                    421,
                    "wrong_host",
                    format!(
                        "Host {h:?} is not an address this gateway serves (an IP address, localhost, or a --server-name)"
                    ),
                ));
            }
            None => return Err(refused(400, "wrong_host", "a request names its Host")),
        }
        if !r.read_only {
            if let Some(o) = r.origin {
                let own = r.host.map(|h| format!("http://{}", h.trim()));
                if own.as_deref() != Some(o.trim()) {
                    return Err(refused(
                        403,
                        "cross_origin",
                        format!(
                            "a change from the page of {o:?}: only the gateway's own page may change anything"
                        ),
                    ));
                }
            }
            let ct = r.content_type.unwrap_or("").to_ascii_lowercase();
            let form_ok = ct.starts_with("application/json")
                || ct.starts_with("application/octet-stream")
                || r.client.is_some();
            if !form_ok {
                return Err(refused(
                    415,
                    "not_json",
                    "a change carries Content-Type: application/json (or an X-Elastica-Client header)",
                ));
            }
        }
        match &self.audience {
            Audience::Local { secret } => {
                if is_relay(r.path) && !r.secret.is_some_and(|s| same_secret(secret, s)) {
                    return Err(refused(
                        403,
                        "relay_secret",
                        "the frame relay needs the secret of the gateway's registry entry (X-Elastica-Secret): elastica commands given the port find it",
                    ));
                }
                Ok(Role::Configure)
            }
            Audience::Remote {
                tokens,
                public_read,
            } => match r.bearer.and_then(|t| tokens.role_of(t)) {
                Some(role) => Ok(role),
                None if r.read_only && *public_read && !is_relay(r.path) => Ok(Role::Read),
                None => Err(refused(
                    401,
                    "unauthorized",
                    "this address needs one of the gateway's tokens (Authorization: Bearer <token>, printed at its start or in its --token-file)",
                )),
            },
        }
    }
}

/// The refusal of a client whose role is less than a route `needs`.
pub fn needs(granted: Role, needed: Role) -> Result<(), Refused> {
    if granted >= needed {
        Ok(())
    } else {
        Err(refused(
            403,
            "forbidden",
            format!(
                "this needs the {} role; the token given has {}",
                needed.name(),
                granted.name()
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn remote() -> Access {
        Access {
            port: 8423,
            names: vec!["scale.lab".into()],
            audience: Audience::Remote {
                tokens: Tokens::parse(
                    "read 0123456789abcdefR\noperate 0123456789abcdefO\n0123456789abcdefC\n",
                )
                .unwrap(),
                public_read: false,
            },
        }
    }

    fn get<'a>(host: &'a str) -> Request<'a> {
        Request {
            read_only: true,
            path: "/api/reading",
            host: Some(host),
            ..Request::default()
        }
    }

    #[test]
    fn the_host_names_the_address_served() {
        let l = Access::local(8421, "s3cr3t".into());
        for h in [
            "127.0.0.1:8421",
            "localhost:8421",
            "[::1]:8421",
            "LOCALHOST",
            "127.0.0.1",
        ] {
            assert_eq!(l.check(&get(h)), Ok(Role::Configure), "{h}");
        }
        for h in [
            "rebind.attacker.example:8421",
            "127.0.0.1:80",
            "10.0.0.1:8421",
            "",
            "[::1]:1",
        ] {
            assert_eq!(
                l.check(&get(h)).map_err(|e| e.kind),
                Err("wrong_host"),
                "{h:?}"
            );
        }
        let r = remote();
        let mut q = get("192.168.1.20:8423");
        q.bearer = Some("0123456789abcdefR");
        assert_eq!(r.check(&q), Ok(Role::Read));
        q.host = Some("scale.lab:8423");
        assert_eq!(r.check(&q), Ok(Role::Read));
        q.host = Some("evil.example:8423");
        assert_eq!(r.check(&q).map_err(|e| e.status), Err(421));
    }

    #[test]
    fn no_other_page_can_change_anything() {
        let l = Access::local(8421, "s3cr3t".into());
        let post = |ct: Option<&'static str>, origin: Option<&'static str>| Request {
            read_only: false,
            path: "/api/tare",
            host: Some("127.0.0.1:8421"),
            origin,
            content_type: ct,
            ..Request::default()
        };
        // What a page elsewhere can send without asking first.
        for ct in [
            None,
            Some("text/plain"),
            Some("multipart/form-data; boundary=x"),
        ] {
            assert_eq!(l.check(&post(ct, None)).map_err(|e| e.status), Err(415));
        }
        assert_eq!(
            l.check(&post(Some("application/json"), Some("null")))
                .map_err(|e| e.kind),
            Err("cross_origin")
        );
        assert_eq!(
            l.check(&post(Some("application/json"), Some("http://evil.example")))
                .map_err(|e| e.kind),
            Err("cross_origin")
        );
        // The gateway's own page, and a script with no Origin.
        assert!(
            l.check(&post(
                Some("application/json"),
                Some("http://127.0.0.1:8421")
            ))
            .is_ok()
        );
        assert!(l.check(&post(Some("application/json"), None)).is_ok());
    }

    #[test]
    fn the_relay_needs_the_secret_and_remote_roles_hold() {
        let l = Access::local(8421, "s3cr3t".into());
        let mut f = Request {
            read_only: false,
            path: "/api/frame",
            host: Some("127.0.0.1:8421"),
            content_type: Some("application/octet-stream"),
            ..Request::default()
        };
        assert_eq!(l.check(&f).map_err(|e| e.kind), Err("relay_secret"));
        f.secret = Some("s3cr3t-not");
        assert_eq!(l.check(&f).map_err(|e| e.kind), Err("relay_secret"));
        f.secret = Some("s3cr3t");
        assert_eq!(l.check(&f), Ok(Role::Configure));
        let r = remote();
        let mut z = Request {
            read_only: false,
            path: "/api/zero",
            host: Some("10.1.2.3:8423"),
            content_type: Some("application/json"),
            ..Request::default()
        };
        assert_eq!(r.check(&z).map_err(|e| e.status), Err(401));
        z.bearer = Some("0123456789abcdefO");
        let role = r.check(&z).unwrap();
        assert_eq!(needs(role, Role::Operate), Ok(()));
        assert_eq!(needs(role, Role::Configure).map_err(|e| e.status), Err(403));
        assert_eq!(Role::of(&Message::Reset), Role::Configure);
        assert_eq!(Role::of(&Message::Tare), Role::Operate);
        assert_eq!(Role::of(&Message::Status), Role::Read);
    }

    proptest::proptest! {
        /// Any headers: no panic; a change that no page could send
        /// without asking first is the only kind let through, and only to
        /// a Host that names the loopback.
        #[test]
        fn any_headers_are_judged_without_a_panic(
            host in proptest::option::of(".{0,40}"),
            origin in proptest::option::of(".{0,40}"),
            ct in proptest::option::of(".{0,40}"),
            client in proptest::option::of("[0-9a-f]{0,16}"),
            secret in proptest::option::of(".{0,20}"),
            read_only: bool,
            relay: bool,
        ) {
            let l = Access::local(8421, "s3cr3t".into());
            let r = Request {
                read_only,
                path: if relay { "/api/frame" } else { "/api/tare" },
                host: host.as_deref(),
                origin: origin.as_deref(),
                content_type: ct.as_deref(),
                client: client.as_deref(),
                secret: secret.as_deref(),
                bearer: None,
            };
            if l.check(&r).is_ok() {
                let h = host.unwrap_or_default().trim().to_ascii_lowercase();
                proptest::prop_assert!(
                    ["localhost", "127.", "[::1]", "::1"].iter().any(|p| h.starts_with(p)),
                    "{h:?}"
                );
                if !read_only {
                    let c = ct.unwrap_or_default().to_ascii_lowercase();
                    proptest::prop_assert!(
                        c.starts_with("application/json")
                            || c.starts_with("application/octet-stream")
                            || client.is_some()
                    );
                }
                if relay {
                    proptest::prop_assert_eq!(secret.as_deref(), Some("s3cr3t"));
                }
            }
        }
    }

    #[test]
    fn weak_tokens_are_refused() {
        assert!(weak_token("aaaaaaaaaaaaaaaa").is_some());
        assert!(weak_token("abababababababab").is_some());
        assert!(weak_token("short").is_some());
        assert!(weak_token("with a space 123456").is_some());
        assert!(weak_token("0123456789abcdef").is_none());
        assert!(Tokens::parse("aaaaaaaaaaaaaaaa\n").is_err());
        assert!(Tokens::parse("admin 0123456789abcdef\n").is_err());
        assert!(Tokens::parse("# only a comment\n").is_err());
        let t = Tokens::generated(&[7u8; 48]);
        assert_eq!(t.each().count(), 3);
    }
}
