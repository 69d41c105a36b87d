//! The server on loopback, as a hostile page or a careless client would
//! use it: wrong `Host` headers are refused, a burst of computes beyond the
//! limit is queued or refused, a client that hangs up starts no compute, and
//! slow or idle connections are closed. Every loop is bounded.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

use wingbeat_bird::study::Loaded;
use wingbeat_bird::Scenario;
use wingbeat_viewer::{router_with, serve_on, ServeOptions, ServerCounts, Source, Viewer};

/// The blackbird's viewer on a free loopback port, guarded by `options`,
/// served by a runtime of its own on another thread.
fn start(options: ServeOptions) -> (SocketAddr, ServerCounts) {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let rt = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
            .unwrap();
        rt.block_on(async move {
            let viewer = Viewer::new(Source::Bird(
                Box::new(Scenario::blackbird()),
                Loaded::default(),
            ));
            let (app, counts) = router_with(viewer, options.clone());
            let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
            tx.send((listener.local_addr().unwrap(), counts)).unwrap();
            serve_on(listener, app, &options).await.unwrap();
        });
    });
    rx.recv_timeout(Duration::from_secs(10)).unwrap()
}

/// A server of one compute at a time and `queue` waiting; its address,
/// counts and `Host`.
fn start_limited(queue: usize) -> (SocketAddr, ServerCounts, String) {
    let (addr, counts) = start(ServeOptions {
        computes: 1,
        queue,
        ..ServeOptions::default()
    });
    (addr, counts, format!("localhost:{}", addr.port()))
}

fn connect(addr: SocketAddr) -> TcpStream {
    let s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(30))).unwrap();
    s
}

/// Sends `request` raw and reads the whole answer (the server closes).
fn raw(addr: SocketAddr, request: &str) -> String {
    let mut s = connect(addr);
    s.write_all(request.as_bytes()).unwrap();
    let mut out = Vec::new();
    let _ = s.read_to_end(&mut out);
    String::from_utf8_lossy(&out).into_owned()
}

fn get(addr: SocketAddr, path: &str, host: &str) -> String {
    raw(
        addr,
        &format!("GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"),
    )
}

fn compute_request(host: &str) -> String {
    let body = "{}";
    format!(
        "POST /api/compute HTTP/1.1\r\nHost: {host}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
        body.len()
    )
}

fn status(answer: &str) -> u16 {
    answer
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(0)
}

#[test]
fn only_its_own_host_names_are_served() {
    let (addr, counts) = start(ServeOptions::default());
    let port = addr.port();
    for host in [
        format!("localhost:{port}"),
        format!("127.0.0.1:{port}"),
        "LOCALHOST".to_string(),
    ] {
        assert_eq!(status(&get(addr, "/api/model", &host)), 200, "{host}");
    }
    // A page on another domain that resolves to this machine (DNS rebinding).
    for host in [
        format!("evil.example:{port}"),
        "localhost.evil.example".to_string(),
        "127.0.0.1.nip.io".to_string(),
    ] {
        let a = get(addr, "/api/model", &host);
        assert_eq!(status(&a), 421, "{host}: {a}");
        assert!(a.contains("this wingbeat viewer serves localhost"), "{a}");
        let a = raw(addr, &compute_request(&host));
        assert_eq!(status(&a), 421, "{host}: {a}");
    }
    // No Host header at all (HTTP/1.0).
    let a = raw(addr, "GET /api/model HTTP/1.0\r\n\r\n");
    assert_eq!(status(&a), 421, "{a}");
    assert_eq!(counts.started(), 0, "no refused request computed");
}

#[test]
fn a_burst_beyond_the_limit_is_queued_or_refused() {
    let (addr, counts, host) = start_limited(2);
    let before = peak_rss_kib();
    let burst: Vec<_> = (0..24)
        .map(|_| {
            let req = compute_request(&host);
            std::thread::spawn(move || raw(addr, &req))
        })
        .collect();
    let answers: Vec<String> = burst.into_iter().map(|t| t.join().unwrap()).collect();
    let ok = answers.iter().filter(|a| status(a) == 200).count();
    let busy: Vec<&String> = answers.iter().filter(|a| status(a) == 503).collect();
    assert_eq!(ok + busy.len(), 24, "every answer a 200 or a 503");
    assert!(ok >= 1, "the first is computed");
    assert!(
        ok <= 24 - busy.len() && counts.started() == ok,
        "{ok} computed, {} started",
        counts.started()
    );
    // All 24 arrive within a compute's time: at most one running and two
    // waiting can be let in at once, so most are refused, each saying so.
    assert!(busy.len() >= 12, "only {} refused of 24", busy.len());
    for a in &busy {
        assert!(a.to_ascii_lowercase().contains("retry-after: 1"), "{a}");
        assert!(a.contains("busy"), "{a}");
    }
    // Memory: an unbounded server held every compute at once (761 MB for 64
    // of the bird); this one holds three at most.
    if let (Some(b), Some(a)) = (before, peak_rss_kib()) {
        assert!(a - b < 400_000, "peak memory grew by {} MB", (a - b) / 1000);
    }
}

#[test]
fn a_client_that_hangs_up_starts_no_compute() {
    let (addr, counts, host) = start_limited(4);
    // One client keeps the only compute busy...
    let first = {
        let req = compute_request(&host);
        std::thread::spawn(move || raw(addr, &req))
    };
    let deadline = Instant::now() + Duration::from_secs(20);
    while counts.started() < 1 {
        assert!(Instant::now() < deadline, "the first compute never started");
        std::thread::sleep(Duration::from_millis(2));
    }
    // ... while three others ask and hang up before their turn.
    for _ in 0..3 {
        let mut s = connect(addr);
        s.write_all(compute_request(&host).as_bytes()).unwrap();
        std::thread::sleep(Duration::from_millis(20));
        drop(s);
    }
    assert_eq!(status(&first.join().unwrap()), 200);
    let deadline = Instant::now() + Duration::from_secs(20);
    while counts.abandoned() < 3 {
        assert!(
            Instant::now() < deadline,
            "the server noticed {} of 3 hang-ups",
            counts.abandoned()
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    // A later request is computed, and the abandoned ones never were.
    assert_eq!(status(&raw(addr, &compute_request(&host))), 200);
    assert_eq!(counts.started(), 2);
}

#[test]
fn slow_and_idle_connections_are_closed() {
    let options = ServeOptions {
        header_timeout: Duration::from_millis(300),
        ..ServeOptions::default()
    };
    let (addr, _) = start(options);
    // Headers begun and never finished.
    closed_within_5_s(addr, b"GET /api/model HTTP/1.1\r\nHo");
    // A connection that says nothing.
    closed_within_5_s(addr, b"");
    // An idle keep-alive connection after one answer.
    let answer = closed_within_5_s(
        addr,
        b"GET /favicon.ico HTTP/1.1\r\nHost: localhost\r\n\r\n",
    );
    assert!(String::from_utf8_lossy(&answer).starts_with("HTTP/1.1 204"));
}

/// Sends `bytes` on a new connection and reads until the server closes it,
/// which must be within 5 s; what it answered.
fn closed_within_5_s(addr: SocketAddr, bytes: &[u8]) -> Vec<u8> {
    let t = Instant::now();
    let mut s = connect(addr);
    s.write_all(bytes).unwrap();
    let mut answer = Vec::new();
    let _ = s.read_to_end(&mut answer);
    assert!(
        t.elapsed() < Duration::from_secs(5),
        "closed after {:?}",
        t.elapsed()
    );
    answer
}

/// This process's peak resident memory (KiB), where the system says.
fn peak_rss_kib() -> Option<i64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}
