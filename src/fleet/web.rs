//! The control centre's HTTP side: the fleet page, its live event stream and the JSON API.
//!
//! How it fits: [`centre`](super::centre) calls [`serve`] with the shared
//! [`View`]; the routes only read it. `GET /` is one self-contained page (`fleet_page.html`,
//! inline CSS and JS) that loads `/api/summary`, follows `GET /events` (server-sent events, one
//! `summary` event per published summary, the same JSON as `/api/summary`) and draws a car's
//! `GET /api/cars/<line>/<car_id>/history`. The JSON is the messages' own fields (serde of
//! `FleetSummary`, `FleetCar`; times as `{sec, nanosec}`, NaN as `null`); km/h appears only
//! on the page (the conversion factor is [`KMH_PER_M_PER_S`], written into the page here).

use std::convert::Infallible;
use std::future::Future;
use std::io;
use std::net::{IpAddr, SocketAddr};
use std::pin::Pin;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::task::{Context, Poll};
use std::time::{Duration, Instant};

use axum::extract::{Path, Request, State};
use axum::http::{header, StatusCode};
use axum::middleware::{self, Next};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use futures::Stream;
use hyper::service::{service_fn, Service as _};
use hyper_util::rt::{TokioIo, TokioTimer};
use hyper_util::service::TowerToHyperService;
use rustls::pki_types::CertificateDer;
use rustls::server::WebPkiClientVerifier;
use thiserror::Error;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::TcpSocket;
use tokio::sync::{oneshot, watch};
use tokio::time::Sleep;
use tokio_rustls::TlsAcceptor;
use x509_parser::prelude::{FromDer, X509Certificate};

use super::keys::Car;
use super::tls::{Identity, CONSOLE_COMMON_NAME};
use super::view::{now_ns, View};
use crate::limits::read::read_text;
use crate::units::KMH_PER_M_PER_S;

const PAGE: &str = include_str!("fleet_page.html");

/// Where the page takes the speed factor from.
const KMH_MARK: &str = "__KMH_PER_M_PER_S__";

/// How long a client has to send a complete request header (also the idle time allowed
/// between two requests on one connection).
pub const HEADER_READ_TIMEOUT: Duration = Duration::from_secs(10);
/// The most HTTP connections open at once (SSE consoles included); past it the oldest that
/// has sent no complete request is closed for the new one, or, when all are serving, the new
/// one is closed at once. Far below the process's descriptor limit (1,024 by default), which Zenoh
/// shares.
pub const MAX_CONNECTIONS: usize = 256;
/// How long a response (or the event stream) may wait on a client that reads nothing before
/// the connection is dropped.
pub const WRITE_STALL: Duration = Duration::from_secs(10);
/// Each connection's kernel send buffer (Linux doubles it): with hyper's own buffer
/// ([`MAX_BUF_BYTES`]) what a client that never reads holds on to.
pub const SEND_BUFFER_BYTES: u32 = 64 << 10;
/// hyper's read and write buffer limit per connection.
pub const MAX_BUF_BYTES: usize = 64 << 10;
/// How often a repeated refusal (a flood) is logged again, with its count.
const LOG_EVERY: Duration = Duration::from_secs(10);

/// The HTTP address could not be bound, or the HTTPS certificates not used.
#[derive(Debug, Error)]
#[error("{field} {addr}: {source}")]
pub struct WebError {
    /// `--http` or `--https`.
    pub field: &'static str,
    /// The address.
    pub addr: SocketAddr,
    /// The OS error, or what is wrong with a certificate file.
    pub source: std::io::Error,
}

/// Binds `addr` and serves the routes until the returned sender fires or is dropped; returns
/// the bound address (the chosen port when `addr` has port 0). `hosts`: the names the `Host`
/// header may carry besides IP literals and `localhost` (DNS rebinding: a page of another
/// origin reaching this port carries its own name).
pub async fn serve(
    addr: SocketAddr,
    view: Arc<View>,
    hosts: Vec<String>,
    tls: Option<&Identity>,
) -> Result<(SocketAddr, oneshot::Sender<()>), WebError> {
    let field = if tls.is_some() { "--https" } else { "--http" };
    let fail = |source| WebError {
        field,
        addr,
        source,
    };
    let acceptor = tls
        .map(|identity| tls_config(identity).map(TlsAcceptor::from))
        .transpose()
        .map_err(|reason| fail(io::Error::other(reason)))?;
    let socket = match addr.ip() {
        IpAddr::V4(_) => TcpSocket::new_v4(),
        IpAddr::V6(_) => TcpSocket::new_v6(),
    }
    .map_err(fail)?;
    socket.set_reuseaddr(true).map_err(fail)?;
    // Accepted sockets inherit it: bounds what a client that never reads keeps buffered.
    socket
        .set_send_buffer_size(SEND_BUFFER_BYTES)
        .map_err(fail)?;
    socket.bind(addr).map_err(fail)?;
    let listener = socket.listen(1024).map_err(fail)?;
    let bound = listener.local_addr().map_err(fail)?;
    let allowed = Arc::new(Hosts {
        port: bound.port(),
        names: hosts.into_iter().map(|h| h.to_ascii_lowercase()).collect(),
        log: Flood::default(),
    });
    let app = router(view).layer(middleware::from_fn_with_state(allowed, check_host));
    let (stop, stopped) = oneshot::channel::<()>();
    tokio::spawn(accept(listener, app, acceptor, stopped));
    Ok((bound, stop))
}

/// The HTTPS server's TLS: the centre's certificate and key, client certificates required and
/// verified against the fleet CA (the console's common name is checked per connection).
fn tls_config(identity: &Identity) -> Result<Arc<rustls::ServerConfig>, String> {
    let pem = |path: &std::path::Path| {
        read_text(path, 64 << 10).map_err(|e| format!("{}: {e}", path.display()))
    };
    let certs = |path: &std::path::Path| -> Result<Vec<CertificateDer<'static>>, String> {
        let text = pem(path)?;
        let certs = rustls_pemfile::certs(&mut text.as_bytes())
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| format!("{}: {e}", path.display()))?;
        if certs.is_empty() {
            return Err(format!("{}: holds no certificate", path.display()));
        }
        Ok(certs)
    };
    let mut roots = rustls::RootCertStore::empty();
    for ca in certs(&identity.root_ca)? {
        roots
            .add(ca)
            .map_err(|e| format!("{}: {e}", identity.root_ca.display()))?;
    }
    let key_text = pem(&identity.private_key)?;
    let key = rustls_pemfile::private_key(&mut key_text.as_bytes())
        .map_err(|e| format!("{}: {e}", identity.private_key.display()))?
        .ok_or_else(|| format!("{}: holds no private key", identity.private_key.display()))?;
    // ring is the provider this build has (zenoh's TLS transport uses it too); rustls
    // deprecates it for lacking post-quantum key exchange, which the fleet link lacks as well.
    #[allow(deprecated)]
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let verifier = WebPkiClientVerifier::builder_with_provider(Arc::new(roots), provider.clone())
        .build()
        .map_err(|e| format!("{}: {e}", identity.root_ca.display()))?;
    let mut config = rustls::ServerConfig::builder_with_provider(provider)
        .with_safe_default_protocol_versions()
        .map_err(|e| e.to_string())?
        .with_client_cert_verifier(verifier)
        .with_single_cert(certs(&identity.certificate)?, key)
        .map_err(|e| format!("{}: {e}", identity.certificate.display()))?;
    config.alpn_protocols = vec![b"http/1.1".to_vec()];
    Ok(Arc::new(config))
}

/// The first common name of the client's certificate (what Zenoh's access control reads too).
fn client_common_name(connection: &rustls::ServerConnection) -> Option<String> {
    let certificate = connection.peer_certificates()?.first()?;
    let (_, parsed) = X509Certificate::from_der(certificate.as_ref()).ok()?;
    let name = parsed.subject().iter_common_name().next()?;
    name.as_str().ok().map(str::to_string)
}

/// A refusal that may come in a flood: logged the first time, then at most every
/// [`LOG_EVERY`] with the count since.
#[derive(Default)]
struct Flood {
    state: Mutex<(u64, Option<Instant>)>,
}

impl Flood {
    fn note(&self, what: impl FnOnce(u64) -> String) {
        let mut state = self.state.lock().unwrap_or_else(PoisonError::into_inner);
        state.0 += 1;
        let due = state.1.is_none_or(|last| last.elapsed() >= LOG_EVERY);
        if due {
            eprintln!("fleet: HTTP: {}", what(state.0));
            *state = (0, Some(Instant::now()));
        }
    }
}

/// The connections open: the cap counts them; at the cap the oldest one that has not yet sent
/// a complete request (a client holding its header open) is closed to make room.
#[derive(Default)]
struct Open {
    next_id: u64,
    /// By id (oldest first): whether it has sent a request, and what closes it.
    connections: std::collections::BTreeMap<u64, (Arc<AtomicBool>, oneshot::Sender<()>)>,
}

impl Open {
    /// Registers a connection; `None` when at the cap with every connection serving requests.
    /// Also returns whether a waiting one was closed for it.
    fn admit(&mut self) -> Option<(u64, Arc<AtomicBool>, oneshot::Receiver<()>, bool)> {
        let mut evicted = false;
        if self.connections.len() >= MAX_CONNECTIONS {
            let waiting = self
                .connections
                .iter()
                .find(|(_, (served, _))| !served.load(Ordering::Relaxed))
                .map(|(id, _)| *id)?;
            if let Some((_, close)) = self.connections.remove(&waiting) {
                let _ = close.send(());
            }
            evicted = true;
        }
        let id = self.next_id;
        self.next_id += 1;
        let served = Arc::new(AtomicBool::new(false));
        let (close, closed) = oneshot::channel();
        self.connections.insert(id, (served.clone(), close));
        Some((id, served, closed, evicted))
    }
}

/// The accept loop: a connection cap, hyper's header-read timeout, a stalled writer dropped.
async fn accept(
    listener: tokio::net::TcpListener,
    app: Router,
    tls: Option<TlsAcceptor>,
    mut stopped: oneshot::Receiver<()>,
) {
    let open = Arc::new(Mutex::new(Open::default()));
    let (closing_tx, closing) = watch::channel(false);
    let over_cap = Flood::default();
    let evicted = Flood::default();
    let failed = Arc::new(Flood::default());
    loop {
        let (stream, peer) = tokio::select! {
            _ = &mut stopped => break,
            accepted = listener.accept() => match accepted {
                Ok(accepted) => accepted,
                Err(e) => {
                    // Out of descriptors (EMFILE) and the like: say so, let some close.
                    over_cap.note(|n| format!("accept failed ({n} times): {e}"));
                    tokio::time::sleep(Duration::from_millis(100)).await;
                    continue;
                }
            },
        };
        let admitted = open.lock().unwrap_or_else(PoisonError::into_inner).admit();
        let Some((id, served, closed, made_room)) = admitted else {
            over_cap.note(|n| {
                format!("refused {n} connection(s), the latest from {peer}: {MAX_CONNECTIONS} open, all serving (the cap)")
            });
            drop(stream);
            continue;
        };
        if made_room {
            evicted.note(|n| {
                format!("{MAX_CONNECTIONS} connections open (the cap): closed {n} that had sent no complete request, for new ones (the latest from {peer})")
            });
        }
        let app = app.clone();
        let closing = closing.clone();
        let failed = failed.clone();
        let open = open.clone();
        let tls = tls.clone();
        tokio::spawn(async move {
            let guarded = StallGuard::new(stream, WRITE_STALL);
            let result = match tls {
                None => serve_connection(guarded, app, served, closed, closing).await,
                Some(acceptor) => {
                    // The handshake counts as the header: the same time limit.
                    match tokio::time::timeout(HEADER_READ_TIMEOUT, acceptor.accept(guarded)).await {
                        Err(_) => Err(format!(
                            "no TLS handshake within {} s",
                            HEADER_READ_TIMEOUT.as_secs()
                        )),
                        Ok(Err(e)) => Err(format!("TLS handshake refused: {e}")),
                        Ok(Ok(stream)) => {
                            match client_common_name(stream.get_ref().1).as_deref() {
                                Some(CONSOLE_COMMON_NAME) => {
                                    serve_connection(stream, app, served, closed, closing).await
                                }
                                other => Err(format!(
                                    "client certificate {other:?} is not the console's ({CONSOLE_COMMON_NAME:?})"
                                )),
                            }
                        }
                    }
                }
            };
            if let Err(why) = result {
                failed.note(|n| format!("closed {n} connection(s), the latest from {peer}: {why}"));
            }
            open.lock()
                .unwrap_or_else(PoisonError::into_inner)
                .connections
                .remove(&id);
        });
    }
    let _ = closing_tx.send(true);
}

/// Serves HTTP/1 on one connection until it ends, is closed to make room (`closed`) or the
/// server stops (`closing`).
async fn serve_connection<I>(
    io: I,
    app: Router,
    served: Arc<AtomicBool>,
    closed: oneshot::Receiver<()>,
    mut closing: watch::Receiver<bool>,
) -> Result<(), String>
where
    I: AsyncRead + AsyncWrite + Unpin + Send + 'static,
{
    let inner = TowerToHyperService::new(app);
    let service = service_fn(move |request| {
        served.store(true, Ordering::Relaxed);
        inner.call(request)
    });
    let mut http = hyper::server::conn::http1::Builder::new();
    http.timer(TokioTimer::new())
        .header_read_timeout(HEADER_READ_TIMEOUT)
        .max_buf_size(MAX_BUF_BYTES);
    let conn = http.serve_connection(TokioIo::new(io), service);
    tokio::pin!(conn);
    let result = tokio::select! {
        r = conn.as_mut() => r,
        // Closed to make room: dropping the connection closes the socket.
        _ = closed => Ok(()),
        _ = closing.changed() => {
            conn.as_mut().graceful_shutdown();
            tokio::time::timeout(Duration::from_secs(1), conn.as_mut())
                .await
                .unwrap_or(Ok(()))
        }
    };
    result.map_err(|e| why(&e))
}

/// A connection error in words.
fn why(e: &hyper::Error) -> String {
    if e.is_timeout() {
        return format!(
            "no complete request header within {} s",
            HEADER_READ_TIMEOUT.as_secs()
        );
    }
    let stalled = std::error::Error::source(e)
        .and_then(|s| s.downcast_ref::<io::Error>())
        .is_some_and(|io| io.kind() == io::ErrorKind::TimedOut);
    if stalled {
        return format!(
            "the client read nothing for {} s (dropped)",
            WRITE_STALL.as_secs()
        );
    }
    e.to_string()
}

/// A TCP stream whose writes fail once the client has taken nothing for `stall`: a console
/// that stops reading is dropped instead of holding its buffers for ever.
struct StallGuard<S> {
    inner: S,
    stall: Duration,
    timer: Option<Pin<Box<Sleep>>>,
}

impl<S> StallGuard<S> {
    fn new(inner: S, stall: Duration) -> StallGuard<S> {
        StallGuard {
            inner,
            stall,
            timer: None,
        }
    }

    /// The write could not proceed: pending until `stall` has passed since the first such
    /// attempt, then an error.
    fn stalled<T>(&mut self, cx: &mut Context<'_>) -> Poll<io::Result<T>> {
        let stall = self.stall;
        let timer = self
            .timer
            .get_or_insert_with(|| Box::pin(tokio::time::sleep(stall)));
        match timer.as_mut().poll(cx) {
            Poll::Ready(()) => Poll::Ready(Err(io::Error::new(
                io::ErrorKind::TimedOut,
                format!("the client read nothing for {} s", stall.as_secs()),
            ))),
            Poll::Pending => Poll::Pending,
        }
    }

    fn progress<T>(
        &mut self,
        polled: Poll<io::Result<T>>,
        cx: &mut Context<'_>,
    ) -> Poll<io::Result<T>> {
        match polled {
            Poll::Ready(r) => {
                self.timer = None;
                Poll::Ready(r)
            }
            Poll::Pending => self.stalled(cx),
        }
    }
}

impl<S: AsyncRead + Unpin> AsyncRead for StallGuard<S> {
    fn poll_read(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().inner).poll_read(cx, buf)
    }
}

impl<S: AsyncWrite + Unpin> AsyncWrite for StallGuard<S> {
    fn poll_write(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        let polled = Pin::new(&mut this.inner).poll_write(cx, buf);
        this.progress(polled, cx)
    }

    fn poll_write_vectored(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        let polled = Pin::new(&mut this.inner).poll_write_vectored(cx, bufs);
        this.progress(polled, cx)
    }

    fn is_write_vectored(&self) -> bool {
        self.inner.is_write_vectored()
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        let polled = Pin::new(&mut this.inner).poll_flush(cx);
        this.progress(polled, cx)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().inner).poll_shutdown(cx)
    }
}

/// The `Host` names served: IP literals, `localhost`, the extra names given, each with the
/// bound port or none.
struct Hosts {
    port: u16,
    names: Vec<String>,
    log: Flood,
}

impl Hosts {
    fn allows(&self, host: &str) -> bool {
        let host = host.to_ascii_lowercase();
        // `[v6]:port`, `name:port`, `[v6]`, `name`, `v4`.
        let (name, port) = match host.rsplit_once(':') {
            Some((name, port))
                if !name.is_empty() && (name.ends_with(']') || !name.contains(':')) =>
            {
                (name, Some(port))
            }
            _ => (host.as_str(), None),
        };
        if port.is_some_and(|p| p.parse::<u16>() != Ok(self.port)) {
            return false;
        }
        let bare = name.trim_start_matches('[').trim_end_matches(']');
        bare.parse::<IpAddr>().is_ok()
            || name == "localhost"
            || self.names.iter().any(|n| n == name)
    }
}

/// Refuses a request whose `Host` is not served here (421), logging floods.
async fn check_host(State(hosts): State<Arc<Hosts>>, request: Request, next: Next) -> Response {
    let host = request
        .headers()
        .get(header::HOST)
        .and_then(|h| h.to_str().ok())
        .unwrap_or("")
        .to_string();
    if hosts.allows(&host) {
        return next.run(request).await;
    }
    let shown = crate::limits::shorten(&host);
    hosts
        .log
        .note(|n| format!("refused {n} request(s) for Host {shown:?} (not an address of this centre; add it with --http-host)"));
    (
        StatusCode::MISDIRECTED_REQUEST,
        format!("Host {shown:?} is not served here\n"),
    )
        .into_response()
}

/// The routes.
pub fn router(view: Arc<View>) -> Router {
    Router::new()
        .route("/", get(page))
        .route("/events", get(events))
        .route("/api/summary", get(summary))
        .route("/api/cars", get(cars))
        .route("/api/cars/{line}/{car_id}/history", get(history))
        .route("/api/refused", get(refused))
        .with_state(view)
}

async fn page() -> Html<String> {
    Html(PAGE.replace(KMH_MARK, &KMH_PER_M_PER_S.to_string()))
}

async fn summary(State(view): State<Arc<View>>) -> Response {
    Json(view.summary.borrow().as_ref().clone()).into_response()
}

async fn cars(State(view): State<Arc<View>>) -> Response {
    Json(view.summary.borrow().cars.clone()).into_response()
}

/// What the centre refused, per car (docs/fleet.md, "What the centre accepts").
async fn refused(State(view): State<Arc<View>>) -> Response {
    let refusals = view.fleet().refusals();
    Json(refusals).into_response()
}

async fn history(
    State(view): State<Arc<View>>,
    Path((line, car_id)): Path<(String, String)>,
) -> Response {
    let car = match Car::new(&line, &car_id) {
        Ok(car) => car,
        Err(e) => return (StatusCode::BAD_REQUEST, e.to_string()).into_response(),
    };
    match view.fleet().history(&car, now_ns()) {
        Some(points) => Json(points).into_response(),
        None => (StatusCode::NOT_FOUND, format!("no car {car} has been seen")).into_response(),
    }
}

/// One `summary` event now, then one per new summary; ends when the centre stops.
async fn events(
    State(view): State<Arc<View>>,
) -> Sse<impl Stream<Item = Result<Event, Infallible>>> {
    let stream =
        futures::stream::unfold((view.summary.clone(), true), |(mut rx, first)| async move {
            if !first {
                rx.changed().await.ok()?;
            }
            let summary = rx.borrow_and_update().clone();
            let event = Event::default()
                .event("summary")
                .json_data(summary.as_ref())
                .ok()?;
            Some((Ok(event), (rx, false)))
        });
    Sse::new(stream).keep_alive(KeepAlive::default())
}
