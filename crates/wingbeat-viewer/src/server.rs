//! The server around the API: only its own host names, a bounded number of
//! computes, work dropped when its client has gone, and timeouts on slow
//! and idle connections.
//!
//! - **Host names.** A page on any domain that resolves to 127.0.0.1 could
//!   otherwise read the model and start computes (DNS rebinding): a request
//!   whose `Host` is not one of [`ServeOptions::hosts`] gets 421.
//! - **Computes.** At most [`ServeOptions::computes`] run at once; up to
//!   [`ServeOptions::queue`] more wait; beyond that a request gets 503 with
//!   `Retry-After`.
//! - **Clients that hang up.** A request's compute is told when its client
//!   has gone (the request's future is dropped): one still waiting never
//!   starts, one running stops at its next step (posing, solving, building
//!   the reply).
//! - **Timeouts.** A connection must send a request's headers within
//!   [`ServeOptions::header_timeout`] (also the time an idle keep-alive
//!   connection stays open); a whole request, body and compute, must finish
//!   within [`ServeOptions::request_timeout`]; at most
//!   [`ServeOptions::connections`] connections are open at once.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use axum::extract::{Request, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use crate::ApiError;

/// How the server guards itself; [`Default`] is what `wingbeat serve` uses.
#[derive(Debug, Clone, PartialEq)]
pub struct ServeOptions {
    /// Host names (without port) accepted in the `Host` header, lower case.
    pub hosts: Vec<String>,
    /// Computes run at once.
    pub computes: usize,
    /// Computes that may wait for one of those.
    pub queue: usize,
    /// Connections open at once.
    pub connections: usize,
    /// Time to send a request's headers, and to keep an idle connection.
    pub header_timeout: Duration,
    /// Time for a whole request.
    pub request_timeout: Duration,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            hosts: ["localhost", "127.0.0.1", "[::1]"]
                .map(String::from)
                .to_vec(),
            computes: 2,
            queue: 8,
            connections: 64,
            header_timeout: Duration::from_secs(10),
            request_timeout: Duration::from_secs(120),
        }
    }
}

/// The host name of a `Host` header: without its port, lower case.
fn host_name(h: &str) -> String {
    let h = h.trim();
    let name = if h.starts_with('[') {
        h.split_inclusive(']').next().unwrap_or(h)
    } else {
        match h.rsplit_once(':') {
            Some((name, port)) if port.bytes().all(|b| b.is_ascii_digit()) => name,
            _ => h,
        }
    };
    name.to_ascii_lowercase()
}

/// Refuses requests for host names this server does not serve.
pub(crate) async fn check_host(
    State(guard): State<Arc<Guard>>,
    req: Request,
    next: Next,
) -> Response {
    let host = req
        .headers()
        .get(header::HOST)
        .and_then(|h| h.to_str().ok())
        .map(host_name);
    match host {
        Some(h) if guard.options.hosts.contains(&h) => {}
        other => {
            return ApiError(
                StatusCode::MISDIRECTED_REQUEST,
                format!(
                    "this wingbeat viewer serves {}, not {}",
                    guard.options.hosts.join(", "),
                    other.map_or("a request without a Host header".to_string(), |h| format!(
                        "`{h}`"
                    ))
                ),
            )
            .into_response()
        }
    }
    next.run(req).await
}

/// Answers 408 to a request not done within the request timeout; dropping
/// it cancels its compute.
pub(crate) async fn time_limit(
    State(guard): State<Arc<Guard>>,
    req: Request,
    next: Next,
) -> Response {
    match tokio::time::timeout(guard.options.request_timeout, next.run(req)).await {
        Ok(r) => r,
        Err(_) => ApiError(
            StatusCode::REQUEST_TIMEOUT,
            format!(
                "the request took longer than {} s",
                guard.options.request_timeout.as_secs()
            ),
        )
        .into_response(),
    }
}

/// The server's shared guards.
#[derive(Debug)]
pub(crate) struct Guard {
    pub(crate) options: ServeOptions,
    running: Arc<Semaphore>,
    /// Computes waiting or running.
    held: AtomicUsize,
    /// Compute requests whose client went before the answer.
    pub(crate) abandoned: AtomicUsize,
    /// Computes started.
    pub(crate) started: AtomicUsize,
}

impl Guard {
    pub(crate) fn new(options: ServeOptions) -> Guard {
        Guard {
            running: Arc::new(Semaphore::new(options.computes.max(1))),
            options,
            held: AtomicUsize::new(0),
            abandoned: AtomicUsize::new(0),
            started: AtomicUsize::new(0),
        }
    }

    /// A place for one compute: waits for a free one, or refuses with 503
    /// when the queue is full.
    pub(crate) async fn slot(self: &Arc<Self>) -> Result<Slot, ApiError> {
        let most = self.options.computes.max(1) + self.options.queue;
        if self.held.fetch_add(1, Ordering::SeqCst) >= most {
            self.held.fetch_sub(1, Ordering::SeqCst);
            return Err(busy());
        }
        let leave = Leave(self.clone());
        let permit = self
            .running
            .clone()
            .acquire_owned()
            .await
            .map_err(|_| busy())?;
        Ok(Slot {
            _permit: permit,
            _leave: leave,
        })
    }
}

fn busy() -> ApiError {
    ApiError(
        StatusCode::SERVICE_UNAVAILABLE,
        "the viewer is busy with other computes; try again in a moment".into(),
    )
}

/// Counts a compute out of [`Guard::held`] when it ends, however it ends.
#[derive(Debug)]
struct Leave(Arc<Guard>);

impl Drop for Leave {
    fn drop(&mut self) {
        self.0.held.fetch_sub(1, Ordering::SeqCst);
    }
}

/// A running compute's place: released when the compute ends.
#[derive(Debug)]
pub(crate) struct Slot {
    _permit: OwnedSemaphorePermit,
    _leave: Leave,
}

/// Whether the client of a compute has gone.
#[derive(Debug, Clone, Default)]
pub(crate) struct Cancel(Arc<AtomicBool>);

impl Cancel {
    pub(crate) fn is_set(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// Held by a compute request's future: dropped with it when the client
/// hangs up (or the request times out), it tells the compute to stop and
/// counts the request as abandoned.
#[derive(Debug)]
pub(crate) struct OnDrop {
    pub(crate) cancel: Cancel,
    guard: Arc<Guard>,
    armed: bool,
}

impl OnDrop {
    pub(crate) fn new(guard: &Arc<Guard>) -> OnDrop {
        OnDrop {
            cancel: Cancel::default(),
            guard: guard.clone(),
            armed: true,
        }
    }

    /// The request was answered: nothing to cancel.
    pub(crate) fn disarm(mut self) {
        self.armed = false;
    }
}

impl Drop for OnDrop {
    fn drop(&mut self) {
        if self.armed {
            self.cancel.0.store(true, Ordering::SeqCst);
            self.guard.abandoned.fetch_add(1, Ordering::SeqCst);
        }
    }
}

/// What the server has done, for tests and benchmarks.
#[derive(Debug, Clone)]
pub struct ServerCounts(pub(crate) Arc<Guard>);

impl ServerCounts {
    /// Compute requests whose client went before the answer.
    #[must_use]
    pub fn abandoned(&self) -> usize {
        self.0.abandoned.load(Ordering::SeqCst)
    }

    /// Computes started (a request whose client had gone before its turn
    /// starts none).
    #[must_use]
    pub fn started(&self) -> usize {
        self.0.started.load(Ordering::SeqCst)
    }
}

/// Adds `Retry-After` to 503 replies.
pub(crate) async fn retry_after(req: Request, next: Next) -> Response {
    let mut r = next.run(req).await;
    if r.status() == StatusCode::SERVICE_UNAVAILABLE {
        r.headers_mut()
            .insert(header::RETRY_AFTER, HeaderValue::from_static("1"));
    }
    r
}

/// Serves `app` on `listener` until the process ends, with the header
/// timeout and connection limit of `options`.
pub async fn serve_on(
    listener: tokio::net::TcpListener,
    app: axum::Router,
    options: &ServeOptions,
) -> std::io::Result<()> {
    use hyper_util::rt::{TokioIo, TokioTimer};
    use hyper_util::service::TowerToHyperService;
    let open = Arc::new(Semaphore::new(options.connections.max(1)));
    loop {
        let permit = open.clone().acquire_owned().await.expect("never closed");
        let stream = match listener.accept().await {
            Ok((s, _)) => s,
            // Out of file descriptors and the like: wait, then go on.
            Err(_) => {
                tokio::time::sleep(Duration::from_millis(50)).await;
                continue;
            }
        };
        let service = TowerToHyperService::new(app.clone());
        let timeout = options.header_timeout;
        tokio::spawn(async move {
            let _ = hyper::server::conn::http1::Builder::new()
                .timer(TokioTimer::new())
                .header_read_timeout(timeout)
                .serve_connection(TokioIo::new(stream), service)
                .await;
            drop(permit);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn host_names_lose_their_port_and_case() {
        assert_eq!(host_name("LocalHost:8000"), "localhost");
        assert_eq!(host_name("127.0.0.1"), "127.0.0.1");
        assert_eq!(host_name("[::1]:8000"), "[::1]");
        assert_eq!(host_name("evil.example:80"), "evil.example");
        assert_eq!(
            host_name("localhost.evil.example"),
            "localhost.evil.example"
        );
    }
}
