//! The gateway's HTTP side (axum): the binary protocol relayed frame by
//! frame for `elastica` commands (`/api/frame`, `/api/frames`), and a JSON
//! API with a live stream for lab scripts and pages (`/api/reading`,
//! `/api/status`, `/api/stream`, `POST /api/zero|tare|clear-tare|home`).
//! Requests are at most 4 KiB, read whole before anything is done; a
//! malformed one is refused without disturbing anyone else. Who may do
//! what is [`super::access`]'s, checked before any route; a
//! reading is served only while it is fresh (else 503 `instrument_lost`,
//! and the streams say `event: lost`).

use super::access::{self, Access, Role};
use super::instrument::{Client, Event, Instrument};
use super::wire::{CLIENT_HEADER, SECRET_HEADER, to_hex};
use crate::status_words::status_words;
use axum::Router;
use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Extension, Path, State};
use axum::http::{Method, StatusCode};
use axum::response::sse::{Event as SseEvent, KeepAlive, Sse};
use axum::response::{IntoResponse, Json, Response};
use axum::routing::{get, post};
use elastica_proto::{Decoder, Frame, MAX_ENCODED, Message, encode, kind, status};
use serde_json::json;
use std::convert::Infallible;
use std::sync::Arc;
use tokio_stream::StreamExt;
use tokio_stream::wrappers::BroadcastStream;
use tokio_stream::wrappers::errors::BroadcastStreamRecvError;

/// The largest request body (bytes).
pub const MAX_BODY: usize = 4096;

/// The routes of a listener with `access`'s rules.
pub fn router(inst: Arc<Instrument>, access: Access, sics: std::net::SocketAddr) -> Router {
    let access = Arc::new(access);
    routes(inst, sics).layer(axum::middleware::from_fn(
        move |mut req: axum::extract::Request, next: axum::middleware::Next| {
            let access = access.clone();
            async move {
                let h = req.headers();
                // A body announced larger than any request: refused before
                // it is waited for.
                let announced = h
                    .get("content-length")
                    .and_then(|v| v.to_str().ok())
                    .map(|v| v.trim().parse::<u64>().unwrap_or(u64::MAX));
                if announced.is_some_and(|n| n > MAX_BODY as u64) {
                    return refused(
                        StatusCode::PAYLOAD_TOO_LARGE,
                        "too_large",
                        &format!("a request body is at most {MAX_BODY} bytes"),
                    );
                }
                let header = |name: &str| h.get(name).and_then(|v| v.to_str().ok());
                let checked = access.check(&access::Request {
                    read_only: matches!(*req.method(), Method::GET | Method::HEAD),
                    path: req.uri().path(),
                    host: header("host"),
                    origin: header("origin"),
                    content_type: header("content-type"),
                    client: header(CLIENT_HEADER),
                    secret: header(SECRET_HEADER),
                    bearer: header("authorization").and_then(|v| v.strip_prefix("Bearer ")),
                });
                let client = header(CLIENT_HEADER).and_then(|c| u64::from_str_radix(c, 16).ok());
                match checked {
                    Ok(role) => {
                        req.extensions_mut().insert(Granted { role, client });
                        next.run(req).await
                    }
                    Err(r) => refusal(&r),
                }
            }
        },
    ))
}

/// What the access checks granted a request: its role, and its client's
/// id if it gave one.
#[derive(Debug, Clone, Copy)]
struct Granted {
    role: Role,
    client: Client,
}

/// An access refusal as a response.
fn refusal(r: &access::Refused) -> Response {
    refused(
        StatusCode::from_u16(r.status).unwrap_or(StatusCode::FORBIDDEN),
        r.kind,
        &r.message,
    )
}

/// The refusal of a request whose role is less than `needed`.
fn needs(g: &Granted, needed: Role) -> Result<(), Response> {
    access::needs(g.role, needed).map_err(|r| refusal(&r))
}

fn routes(inst: Arc<Instrument>, sics: std::net::SocketAddr) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/api/config/{key}", get(config_get).put(config_set))
        .route("/api/shape", get(shape))
        .route("/api/frame", post(frame))
        .route("/api/frames", get(frames))
        .route("/api/reading", get(reading))
        .route(
            "/api/status",
            get(move |st: State<Arc<Instrument>>| status_json(st, sics)),
        )
        .route("/api/stream", get(stream))
        .route("/api/{action}", post(action))
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .with_state(inst)
}

fn refused(code: StatusCode, kind: &str, message: &str) -> Response {
    (
        code,
        Json(json!({"error": {"kind": kind, "message": message}})),
    )
        .into_response()
}

/// One binary request frame in, its reply frame out. The stream is the
/// gateway's: StreamStart and StreamStop are answered here (the readings
/// come on `/api/frames`), everything else is the instrument's answer.
async fn frame(
    State(inst): State<Arc<Instrument>>,
    Extension(g): Extension<Granted>,
    body: Bytes,
) -> Response {
    let mut d = Decoder::new();
    let Some(Ok(f)) = body.iter().find_map(|&b| d.push(b)) else {
        return refused(StatusCode::BAD_REQUEST, "malformed", "not one whole frame");
    };
    if let Err(r) = needs(&g, Role::of(&f.msg)) {
        return r;
    }
    let reply = match f.msg {
        Message::StreamStart { .. } => Ok(Message::Ack {
            of: kind::STREAM_START,
        }),
        Message::StreamStop => Ok(Message::Ack {
            of: kind::STREAM_STOP,
        }),
        m => tokio::task::spawn_blocking(move || inst.request_from(g.client, m))
            .await
            .unwrap_or_else(|_| Err(crate::error::CliError::invalid("the gateway failed"))),
    };
    // The client's own stream is what it asked the gateway for, not the
    // gateway's stream from the instrument.
    let reply = reply.map(|m| match m {
        Message::StatusReply {
            flags, uptime_ms, ..
        } => Message::StatusReply {
            flags,
            uptime_ms,
            rate_hz: 0,
        },
        m => m,
    });
    match reply {
        Ok(msg) => encoded(&Frame { seq: f.seq, msg }).into_response(),
        Err(e) => refused(StatusCode::SERVICE_UNAVAILABLE, e.kind, &e.message),
    }
}

/// A frame as the serial line carries it: a delimiter, the frame.
fn encoded(f: &Frame) -> Vec<u8> {
    let mut buf = [0u8; MAX_ENCODED + 1];
    match encode(f, &mut buf[1..]) {
        Ok(n) => buf[..n + 1].to_vec(),
        Err(_) => Vec::new(),
    }
}

/// The page: the same display as the terminal's, plain HTML and
/// JavaScript from the binary.
async fn page() -> impl IntoResponse {
    (
        [("content-type", "text/html; charset=utf-8")],
        include_str!("page.html"),
    )
}

/// The rod's deformed shape at the present gross weight (core's model of
/// the frictionless balance at it), for drawing: points (m).
async fn shape(State(inst): State<Arc<Instrument>>) -> Response {
    let i = inst.clone();
    let gross = match tokio::task::spawn_blocking(move || i.request(Message::GetZero)).await {
        Ok(Ok(Message::ZeroReply(z))) if z.gross_n.is_finite() => z.gross_n,
        _ => {
            return refused(
                StatusCode::SERVICE_UNAVAILABLE,
                "no_weight",
                "no weight to draw",
            );
        }
    };
    let Some(s) = inst.settings().scale else {
        return refused(
            StatusCode::SERVICE_UNAVAILABLE,
            "scale",
            "the configuration is no scale",
        );
    };
    let mut pts = [elastica_core::shape::Point::default(); 200];
    let drawn = elastica_core::equilibrium(&s, gross)
        .and_then(|e| elastica_core::shape::rod_shape(&s, &e, &mut pts).map(|_| e));
    match drawn {
        Ok(e) => Json(json!({
            "p2_n": crate::output::json_number(gross),
            "a_eq_m": crate::output::json_number(e.a_eq_m),
            "points": pts.iter().map(|p| [p.x_m, p.y_m]).collect::<Vec<_>>(),
        }))
        .into_response(),
        Err(e) => refused(StatusCode::SERVICE_UNAVAILABLE, e.kind(), &e.to_string()),
    }
}

/// The query of `/api/frames`: `raw=1` for readings with the encoders'
/// raw values.
#[derive(Debug, serde::Deserialize)]
struct FramesQuery {
    raw: Option<u8>,
}

/// Every reading and guidance as frames (hexadecimal), as Server-Sent
/// Events; readings with their raw values only for `?raw=1`.
async fn frames(
    State(inst): State<Arc<Instrument>>,
    axum::extract::Query(q): axum::extract::Query<FramesQuery>,
) -> impl IntoResponse {
    let raw = q.raw == Some(1);
    let live = events(&inst);
    inst.tap("subscribed frames");
    let s = live.filter_map(move |e| match e {
        Err(n) => Some(Ok::<_, Infallible>(lagged(lagged_text(n)))),
        Ok(e) => frame_event(e, raw),
    });
    Sse::new(s).keep_alive(KeepAlive::new().interval(super::conn::KEEP_ALIVE))
}

/// An event of `/api/frames`.
fn frame_event(e: Event, raw: bool) -> Option<Result<SseEvent, Infallible>> {
    match e {
        Event::Frame(seq, msg) => {
            let msg = match msg {
                Message::MeasurementRaw(m, _) if !raw => Message::Measurement(m),
                m => m,
            };
            Some(Ok(
                SseEvent::default().data(to_hex(&encoded(&Frame { seq, msg })))
            ))
        }
        Event::Lost(why) => Some(Ok(SseEvent::default().event("lost").data(why))),
        Event::Back => Some(Ok(SseEvent::default()
            .event("back")
            .data("readings are fresh again"))),
    }
}

/// The sentence of a subscriber that fell `n` events behind.
fn lagged_text(n: u64) -> String {
    format!(
        "this client read too slowly: the gateway dropped {n} events for it and ends its stream"
    )
}

/// The last event of a stream whose subscriber fell behind.
fn lagged(data: String) -> SseEvent {
    SseEvent::default().event("lagged").data(data)
}

/// The instrument's events from now on, after its loss if it is lost
/// now (a subscriber hears at once that no reading will come); one that
/// falls behind by more than the events kept gets `Err(dropped)` and
/// nothing after it, never a silent gap.
fn events(inst: &Instrument) -> impl tokio_stream::Stream<Item = Result<Event, u64>> + use<> {
    let now: Vec<Result<Event, u64>> = match inst.current() {
        Err(e) if e.kind == "instrument_lost" => vec![Ok(Event::Lost(e.message))],
        _ => vec![],
    };
    let mut ended = false;
    let live = BroadcastStream::new(inst.events.subscribe())
        .map(|e| e.map_err(|BroadcastStreamRecvError::Lagged(n)| n))
        .take_while(move |e| {
            let go = !ended;
            ended |= e.is_err();
            go
        });
    tokio_stream::iter(now).chain(live)
}

/// A reading as JSON: full precision in N, the rounded text a person
/// reads, the status in words.
fn reading_json(inst: &Instrument, seq: u16, m: &elastica_proto::Measurement) -> serde_json::Value {
    let s = &inst.settings().shown;
    let weight = crate::reading::weighed(m);
    let num = |v: Option<f64>| v.map_or(serde_json::Value::Null, crate::output::json_number);
    json!({
        "seq": seq,
        "t_s": m.t_ms as f64 / 1000.0,
        "net_n": num(weight.map(|w| w.net_n)),
        "sigma_n": num(weight.map(|w| w.sigma_n)),
        "repeat_sigma_n": num(weight.map(|w| w.repeat_sigma_n)),
        "shown": weight.map(|w| s.with_unit(w.net_n)),
        "unit": s.symbol(),
        "d": crate::output::json_number(s.interval()),
        "stable": m.status & status::STABLE != 0,
        "flags": m.status,
        "status": status_words(m.status),
        "action": status::action(m.status),
    })
}

async fn reading(State(inst): State<Arc<Instrument>>) -> Response {
    match inst.current() {
        Ok((seq, m)) => Json(reading_json(&inst, seq, &m)).into_response(),
        Err(e) => refused(StatusCode::SERVICE_UNAVAILABLE, e.kind, &e.message),
    }
}

async fn status_json(State(inst): State<Arc<Instrument>>, sics: std::net::SocketAddr) -> Response {
    let i = inst.clone();
    let zero = tokio::task::spawn_blocking(move || i.request(Message::GetZero))
        .await
        .ok()
        .and_then(Result::ok);
    let set = inst.settings();
    let s = &set.shown;
    let f = set.firmware;
    let mut o = json!({
        "device_id": format!("{:016x}", set.device_id),
        "firmware": format!("{}.{}.{}", f[0], f[1], f[2]),
        "capacity_n": crate::output::json_number(set.capacity_n),
        "sics": sics.to_string(),
        "fresh_ms": inst.fresh_ms,
    });
    match inst.current() {
        Ok((seq, m)) => {
            o["state"] = json!("ok");
            o["reading"] = reading_json(&inst, seq, &m);
            if let Some(g) = inst
                .guidance()
                .and_then(|g| crate::status_words::guidance_text(&g, m.status))
            {
                o["guidance"] = json!(g);
            }
        }
        Err(e) => {
            o["state"] = json!(e.kind);
            o["error"] = json!({"kind": e.kind, "message": e.message});
        }
    }
    if let Some(Message::ZeroReply(z)) = zero {
        o["zero"] = json!({
            "zero_n": crate::output::json_number(z.zero_n),
            "tare_n": crate::output::json_number(z.tare_n),
            "tare": s.with_unit(z.tare_n),
            "zero": s.with_unit(z.zero_n),
        });
    }
    Json(o).into_response()
}

/// Every reading as JSON, as Server-Sent Events (the event id is its
/// sequence number).
async fn stream(State(inst): State<Arc<Instrument>>) -> impl IntoResponse {
    let i = inst.clone();
    let s = events(&inst).filter_map(move |e| match e {
        Err(n) => Some(Ok::<_, Infallible>(lagged(
            json!({"error": {"kind": "lagged", "message": lagged_text(n)}}).to_string(),
        ))),
        Ok(e) => reading_event(&i, e),
    });
    Sse::new(s).keep_alive(KeepAlive::new().interval(super::conn::KEEP_ALIVE))
}

/// An event of `/api/stream`.
fn reading_event(i: &Instrument, e: Event) -> Option<Result<SseEvent, Infallible>> {
    match e {
        Event::Frame(seq, Message::Measurement(m) | Message::MeasurementRaw(m, _)) => {
            Some(Ok(SseEvent::default()
                .id(seq.to_string())
                .data(reading_json(i, seq, &m).to_string())))
        }
        Event::Frame(..) => None,
        Event::Lost(why) => Some(Ok(SseEvent::default()
            .event("lost")
            .data(json!({"error": {"kind": "instrument_lost", "message": why}}).to_string()))),
        Event::Back => Some(Ok(SseEvent::default()
            .event("back")
            .data(json!({"state": "ok"}).to_string()))),
    }
}

/// A key's value as JSON: `{"key", "value", "unit"}`.
fn key_value(k: &elastica_proto::config_key::ConfigKey, value: f64) -> Response {
    Json(json!({"key": k.name, "value": crate::output::json_number(value), "unit": k.unit}))
        .into_response()
}

/// Runs `work` (requests to the instrument, which block) off the async
/// threads. Its error is the response a client gets: the instrument's
/// failure as `failed` says (503 for a link that is gone, 400 for a value
/// the host refused), the gateway's own failure as 500.
async fn blocking<F>(failed: StatusCode, work: F) -> Result<Message, Response>
where
    F: FnOnce() -> Result<Message, crate::error::CliError> + Send + 'static,
{
    match tokio::task::spawn_blocking(work).await {
        Ok(Ok(m)) => Ok(m),
        Ok(Err(e)) => Err(refused(failed, e.kind, &e.message)),
        Err(_) => Err(refused(
            StatusCode::INTERNAL_SERVER_ERROR,
            "gateway",
            "failed",
        )),
    }
}

/// A reply that is none of those the request expects.
fn unexpected(m: &Message) -> Response {
    refused(
        StatusCode::BAD_GATEWAY,
        "device",
        &format!("unexpected reply {m:?}"),
    )
}

/// `GET /api/config/{key}`: one key's value.
async fn config_get(State(inst): State<Arc<Instrument>>, Path(key): Path<String>) -> Response {
    let k = match crate::commands::config::key_of(&key) {
        Ok(k) => k,
        Err(e) => return refused(StatusCode::NOT_FOUND, e.kind, &e.message),
    };
    let r = blocking(StatusCode::SERVICE_UNAVAILABLE, move || {
        inst.request(Message::GetConfig { key: k.id })
    })
    .await;
    match r {
        Ok(Message::ConfigValue { value, .. }) => key_value(&k, value),
        Ok(m) => unexpected(&m),
        Err(r) => r,
    }
}

/// `PUT /api/config/{key}` with `{"value": ...}` (a number in the key's
/// unit, or for `display_unit` a unit's symbol): checked as
/// `elastica config set` checks it (the key's domain, then the firmware's
/// validation of the whole configuration), then set and stored.
async fn config_set(
    State(inst): State<Arc<Instrument>>,
    Extension(g): Extension<Granted>,
    Path(key): Path<String>,
    body: Bytes,
) -> Response {
    if let Err(r) = needs(&g, Role::Configure) {
        return r;
    }
    let k = match crate::commands::config::key_of(&key) {
        Ok(k) => k,
        Err(e) => return refused(StatusCode::NOT_FOUND, e.kind, &e.message),
    };
    let v: serde_json::Value = match serde_json::from_slice(&body) {
        Ok(v) => v,
        Err(e) => {
            return refused(
                StatusCode::BAD_REQUEST,
                "malformed",
                &format!("not JSON: {e}"),
            );
        }
    };
    let text = match &v["value"] {
        serde_json::Value::Number(n) => n.to_string(),
        serde_json::Value::String(s) => s.clone(),
        _ => {
            return refused(
                StatusCode::BAD_REQUEST,
                "malformed",
                "give {\"value\": a number or a unit}",
            );
        }
    };
    let value = match crate::commands::config::parse_value(&k, &text) {
        Ok(v) => v,
        Err(e) => return refused(StatusCode::BAD_REQUEST, e.kind, &e.message),
    };
    let r = blocking(StatusCode::BAD_REQUEST, move || {
        // The whole configuration as it would be, checked first.
        let mut now = elastica_firmware::pipeline::Config::default();
        for key in elastica_proto::config_key::KEYS {
            if let Ok(Message::ConfigValue { value, .. }) =
                inst.request(Message::GetConfig { key: key.id })
            {
                let _ = now.set_key(key.id, value);
            }
        }
        crate::commands::config::with_values(&now, &[(k.id, value)])?;
        inst.request_from(g.client, Message::SetConfig { key: k.id, value })
    })
    .await;
    match r {
        Ok(Message::ConfigValue { value, .. }) => key_value(&k, value),
        Ok(m) => refused(
            StatusCode::CONFLICT,
            "refused",
            &crate::link::reply_error(k.name, m).message,
        ),
        Err(r) => r,
    }
}

/// `POST /api/zero`, `tare`, `clear-tare`, `home`.
async fn action(
    State(inst): State<Arc<Instrument>>,
    Extension(g): Extension<Granted>,
    Path(action): Path<String>,
    // Read whole (at most 4 KiB) before anything is done.
    _body: Bytes,
) -> Response {
    if let Err(r) = needs(&g, Role::Operate) {
        return r;
    }
    let msg = match action.as_str() {
        "zero" => Message::Zero,
        "tare" => Message::Tare,
        "clear-tare" => Message::ClearTare,
        "home" => Message::Home,
        other => {
            return refused(
                StatusCode::NOT_FOUND,
                "unknown",
                &format!("no action {other:?}: zero, tare, clear-tare, home"),
            );
        }
    };
    let what = action.clone();
    let r = blocking(StatusCode::SERVICE_UNAVAILABLE, move || {
        inst.request_from(g.client, msg)
    })
    .await;
    match r {
        Ok(Message::Ack { .. }) => Json(json!({"result": "ok"})).into_response(),
        Ok(Message::Error { code, .. }) => refused(
            StatusCode::CONFLICT,
            "refused",
            &crate::display::state::refusal(&what, code),
        ),
        Ok(m) => unexpected(&m),
        Err(r) => r,
    }
}
