//! `zpb serve`: a local prediction server.
//!
//! - `GET /api/v1/` — the tawhiri API v1 (CUSF/SondeHub predictor; [`tawhiri`]): kinematic standard
//!   and float profiles through the configured weather, in tawhiri's JSON (or CSV and KML as
//!   SondeHub's tawhiri writes them), with tawhiri's error object;
//! - `POST /api/zpb/v1/simulate|plan|montecarlo` — zpb's own flights, plans and Monte Carlo
//!   ([`zpb_api`]), the objects `zpb simulate|plan|montecarlo --json` print;
//! - `GET /` — the planning page ([`page`]).
//!
//! The server is a bounded pool: one thread accepts connections into a queue of fixed length (a
//! full queue is answered `503` at once), `workers` threads each take one connection, read one
//! request within [`http::Limits`], answer it and close. A computation runs on a thread of its own
//! so that its answer is cut at the time limit (`503`); the worker waits for it to finish before
//! taking the next connection, so at most `workers` computations ever run. Shutdown ([`Running::stop`],
//! or SIGINT/SIGTERM in [`serve_until_signalled`]) stops accepting, answers what is queued, lets the
//! requests in flight finish (each within its time limit) and returns.

pub mod http;
pub mod page;
pub mod tawhiri;
pub mod zpb_api;

use http::{Limits, Request, Response};
use std::net::{IpAddr, Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};
use zpb::Scenario;
use zpb::UtcInstant;

/// Most workers a server may have.
pub const MAX_WORKERS: usize = 64;
/// Connections waiting for a worker, per worker.
pub const QUEUE_PER_WORKER: usize = 8;
/// Longest time limit, s.
pub const MAX_TIME_LIMIT_S: f64 = 3600.0;

/// What to serve and how.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    pub bind: IpAddr,
    /// 0: any free port (the bound address is [`Running::addr`]).
    pub port: u16,
    /// The weather of the tawhiri API: a scenario file, or a folder with `scenario.json` (as `zpb
    /// weather fetch --scenario` writes); `None`: the embedded paper-table1 scenario.
    pub weather: Option<PathBuf>,
    /// Where mission (and strategy) names are looked up.
    pub missions: PathBuf,
    /// Where scenario names are looked up.
    pub scenarios: PathBuf,
    pub workers: usize,
    /// Longest time one request may compute before it is answered `503`, s.
    pub time_limit_s: f64,
    pub limits: Limits,
    /// No request log on stderr.
    pub quiet: bool,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            bind: IpAddr::V4(Ipv4Addr::LOCALHOST),
            port: 8000,
            weather: None,
            missions: PathBuf::from("strategies"),
            scenarios: PathBuf::from("scenarios"),
            workers: std::thread::available_parallelism().map_or(2, |n| n.get()).min(MAX_WORKERS),
            time_limit_s: 120.0,
            limits: Limits::default(),
            quiet: false,
        }
    }
}

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    #[error("{option} = {value}: {rule}")]
    Option { option: &'static str, value: String, rule: String },
    #[error("--weather {path}: {}", .cause.chain())]
    Weather {
        path: String,
        #[source]
        cause: Box<zpb::ZpbError>,
    },
    #[error("--weather {path}: the folder has no scenario.json (write one with `zpb weather fetch ... --scenario FILE`, or give a scenario file)")]
    NoScenarioInFolder { path: String },
    #[error("cannot listen on {addr}: {cause}")]
    Bind {
        addr: SocketAddr,
        #[source]
        cause: std::io::Error,
    },
    #[error("cannot start the server's threads: {0}")]
    Threads(#[source] std::io::Error),
}

/// The configured weather: the scenario whose atmosphere, wind and terrain the tawhiri API flies.
pub fn load_weather(path: Option<&Path>) -> Result<(Scenario, String), ServeError> {
    let Some(path) = path else {
        return Ok((
            Scenario::embedded_default(),
            "the embedded paper-table1 scenario (the paper's wind fit of 8 August 2019, USSA-1976); give --weather for a forecast".into(),
        ));
    };
    let file = if path.is_dir() { path.join("scenario.json") } else { path.to_path_buf() };
    if path.is_dir() && !file.is_file() {
        return Err(ServeError::NoScenarioInFolder { path: path.display().to_string() });
    }
    let s = Scenario::from_path(&file)
        .map_err(|cause| ServeError::Weather { path: path.display().to_string(), cause: Box::new(cause) })?;
    let described =
        format!("{} ({}, wind {})", file.display(), s.name(), s.inputs_echo(&zpb::Strategy::None {}, None).wind);
    Ok((s, described))
}

/// What every request sees.
pub(crate) struct State {
    pub config: Config,
    pub weather: Scenario,
    /// The weather in words (for `status` and the log).
    pub weather_source: String,
    /// tawhiri's `dataset`: the configured weather's time.
    pub dataset: UtcInstant,
    pub served: AtomicU64,
    pub stopping: AtomicBool,
}

/// A running server.
pub struct Running {
    addr: SocketAddr,
    state: Arc<State>,
    acceptor: Option<JoinHandle<()>>,
    workers: Vec<JoinHandle<()>>,
}

/// The address to connect to so that a blocked `accept` returns (the bound one; loopback for a
/// wildcard bind).
fn wake_address(addr: SocketAddr) -> SocketAddr {
    let ip = match addr.ip() {
        IpAddr::V4(v) if v.is_unspecified() => IpAddr::V4(Ipv4Addr::LOCALHOST),
        IpAddr::V6(v) if v.is_unspecified() => IpAddr::V6(std::net::Ipv6Addr::LOCALHOST),
        ip => ip,
    };
    SocketAddr::new(ip, addr.port())
}

impl Running {
    /// The bound address.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Requests answered so far.
    pub fn served(&self) -> u64 {
        self.state.served.load(Ordering::Relaxed)
    }

    /// Stops accepting, answers the queued connections, lets the requests in flight finish and
    /// returns the number of requests answered.
    pub fn stop(mut self) -> u64 {
        self.begin_stop();
        if let Some(a) = self.acceptor.take() {
            let _ = a.join();
        }
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
        self.served()
    }

    fn begin_stop(&self) {
        if !self.state.stopping.swap(true, Ordering::SeqCst) {
            // Unblock the accept call; the acceptor sees the flag and ends.
            let _ = TcpStream::connect_timeout(&wake_address(self.addr), Duration::from_secs(1));
        }
    }
}

/// Starts a server: validates the options, loads the weather (GFS is decoded once, here), binds and
/// starts the threads.
pub fn start(config: Config) -> Result<Running, ServeError> {
    if !(1..=MAX_WORKERS).contains(&config.workers) {
        return Err(ServeError::Option {
            option: "--workers",
            value: config.workers.to_string(),
            rule: format!("must be in [1, {MAX_WORKERS}]"),
        });
    }
    let limit_s = config.time_limit_s;
    if !(limit_s > 0.0 && limit_s <= MAX_TIME_LIMIT_S) {
        return Err(ServeError::Option {
            option: "--time-limit-s",
            value: limit_s.to_string(),
            rule: format!("must be in (0, {MAX_TIME_LIMIT_S}] s"),
        });
    }
    for (option, dir) in [("--missions", &config.missions), ("--scenarios", &config.scenarios)] {
        if !dir.is_dir() {
            return Err(ServeError::Option {
                option,
                value: dir.display().to_string(),
                rule: "is not a folder".into(),
            });
        }
    }
    let (weather, weather_source) = load_weather(config.weather.as_deref())?;
    let addr = SocketAddr::new(config.bind, config.port);
    let listener = TcpListener::bind(addr).map_err(|cause| ServeError::Bind { addr, cause })?;
    let addr = listener.local_addr().map_err(|cause| ServeError::Bind { addr, cause })?;
    let dataset = zpb::dataset_time(&weather);
    let workers = config.workers;
    let state = Arc::new(State {
        config,
        weather,
        weather_source,
        dataset,
        served: AtomicU64::new(0),
        stopping: AtomicBool::new(false),
    });
    let (tx, rx) = mpsc::sync_channel::<TcpStream>(workers * QUEUE_PER_WORKER);
    let rx = Arc::new(Mutex::new(rx));
    let mut handles = Vec::new();
    for k in 0..workers {
        let (state, rx) = (state.clone(), rx.clone());
        let h = std::thread::Builder::new()
            .name(format!("zpb-worker-{k}"))
            .spawn(move || worker(&state, &rx))
            .map_err(ServeError::Threads)?;
        handles.push(h);
    }
    let st = state.clone();
    let acceptor = std::thread::Builder::new()
        .name("zpb-accept".into())
        .spawn(move || accept(listener, &st, tx))
        .map_err(ServeError::Threads)?;
    Ok(Running { addr, state, acceptor: Some(acceptor), workers: handles })
}

/// Serves until SIGINT or SIGTERM, then shuts down gracefully (a second signal ends the process at
/// once); `ready` is called with the bound address once the server listens.
pub fn serve_until_signalled(config: Config, ready: impl FnOnce(SocketAddr, &str)) -> Result<u64, ServeError> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]).map_err(ServeError::Threads)?;
    let running = start(config)?;
    ready(running.addr(), &running.state.weather_source);
    if let Some(sig) = signals.forever().next() {
        let name = if sig == SIGINT { "SIGINT" } else { "SIGTERM" };
        log(&format!("zpb serve: {name}: finishing the requests in flight (a second signal stops at once)"));
    }
    std::thread::spawn(move || {
        if signals.forever().next().is_some() {
            std::process::exit(130);
        }
    });
    Ok(running.stop())
}

fn accept(listener: TcpListener, state: &State, queue: SyncSender<TcpStream>) {
    for conn in listener.incoming() {
        if state.stopping.load(Ordering::SeqCst) {
            break;
        }
        let Ok(mut stream) = conn else {
            // Out of file descriptors, or a connection reset before it was accepted: pause, go on.
            std::thread::sleep(Duration::from_millis(10));
            continue;
        };
        match queue.try_send(stream) {
            Ok(()) => {}
            Err(TrySendError::Full(s) | TrySendError::Disconnected(s)) => {
                stream = s;
                let _ = stream.set_write_timeout(Some(Duration::from_secs(1)));
                let r = error(503, "BusyException", "every worker is busy and the queue is full: try again shortly")
                    .with_header("Retry-After", "1");
                http::write_response(&mut stream, &r, false);
                state.served.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
    // Dropping the sender lets the workers finish the queue and end.
}

fn worker(state: &Arc<State>, queue: &Mutex<Receiver<TcpStream>>) {
    loop {
        let next = queue.lock().map(|q| q.recv());
        let Ok(Ok(mut stream)) = next else { return };
        let started = Instant::now();
        let limits = state.config.limits;
        let _ = stream.set_read_timeout(Some(limits.io_timeout));
        let _ = stream.set_write_timeout(Some(limits.io_timeout));
        let (request, answer) = match http::read_request(&mut stream, &limits) {
            Ok(r) => {
                let (answer, running) = route(state, &r);
                (Some(r), Some((answer, running)))
            }
            Err(e) => (None, e.answer().map(|(status, why)| (error(status, "RequestException", &why), None))),
        };
        let Some((response, still_running)) = answer else { continue };
        let head = request.as_ref().is_some_and(|r| r.method == "HEAD");
        http::write_response(&mut stream, &response, head);
        state.served.fetch_add(1, Ordering::Relaxed);
        if !state.config.quiet {
            let (m, p) = request.as_ref().map_or(("-", "-"), |r| (r.method.as_str(), r.path.as_str()));
            log(&format!("{m} {p} {} {:.1} ms", response.status, started.elapsed().as_secs_f64() * 1e3));
        }
        // A computation cut by the time limit still holds this worker until it ends (so that at most
        // `workers` run), unless the server is stopping.
        if let Some(rx) = still_running {
            while let Err(RecvTimeoutError::Timeout) = rx.recv_timeout(Duration::from_millis(100)) {
                if state.stopping.load(Ordering::SeqCst) {
                    break;
                }
            }
        }
    }
}

/// One line on stderr; a line that cannot be written (stderr closed or full) is dropped, never a
/// panic that would end a worker.
fn log(line: &str) {
    use std::io::Write as _;
    let mut e = std::io::stderr().lock();
    let _ = writeln!(e, "{line}").and_then(|_| e.flush());
}

/// An error in tawhiri's form: `{"error": {"type", "description"}}` (the tawhiri API adds its
/// `metadata`).
pub(crate) fn error(status: u16, kind: &str, description: &str) -> Response {
    Response::json(status, &serde_json::json!({"error": {"type": kind, "description": description}}))
}

/// The answer of a computation that may still be running after its time limit.
type Pending = Option<Receiver<Response>>;

/// Runs `work` on a thread of its own and answers with its response, or `503` once the time limit has
/// passed (the receiver of the late answer is returned with it).
fn within_time_limit(
    state: &Arc<State>,
    work: impl FnOnce(&State) -> Response + Send + 'static,
) -> (Response, Pending) {
    let (tx, rx) = mpsc::channel();
    let st = state.clone();
    let spawned = std::thread::Builder::new().name("zpb-compute".into()).spawn(move || {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(&st))).unwrap_or_else(|_| {
            error(500, "InternalException", "the computation failed unexpectedly (a bug: please report it)")
        });
        let _ = tx.send(r);
    });
    if spawned.is_err() {
        return (error(503, "BusyException", "cannot start a computation thread: try again shortly"), None);
    }
    let limit_s = state.config.time_limit_s;
    match rx.recv_timeout(Duration::from_secs_f64(limit_s)) {
        Ok(r) => (r, None),
        Err(RecvTimeoutError::Timeout) => (
            error(
                503,
                "TimeLimitException",
                &format!(
                    "the request did not finish within the server's time limit of {} s (ask for less work: fewer runs, a shorter flight; or start the server with a longer --time-limit-s)",
                    limit_s
                ),
            ),
            Some(rx),
        ),
        Err(RecvTimeoutError::Disconnected) => (error(500, "InternalException", "the computation ended without an answer"), None),
    }
}

fn route(state: &Arc<State>, r: &Request) -> (Response, Pending) {
    let get = matches!(r.method.as_str(), "GET" | "HEAD");
    let post = r.method == "POST";
    let path = r.path.as_str();
    let allow = |methods: &'static str| {
        error(405, "RequestException", &format!("{} {path}: use {methods}", r.method)).with_header("Allow", methods)
    };
    match path {
        "/api/v1/" | "/api/v1" => {
            if !get {
                return (tawhiri::with_cors(allow("GET")), None);
            }
            let q = r.query.clone();
            within_time_limit(state, move |s| tawhiri::answer(s, &q))
        }
        "/api/zpb/v1/simulate" | "/api/zpb/v1/plan" | "/api/zpb/v1/montecarlo" => {
            if !post {
                return (allow("POST"), None);
            }
            let body = match zpb_api::json_body(r) {
                Ok(b) => b,
                Err(e) => return (e, None),
            };
            let which = path.rsplit('/').next().unwrap_or("").to_string();
            within_time_limit(state, move |s| zpb_api::answer(s, &which, body))
        }
        "/api/zpb/v1/status" if get => (zpb_api::status(state), None),
        p if p.starts_with("/api/zpb/v1/missions") && get => {
            let name = p.trim_start_matches("/api/zpb/v1/missions").trim_start_matches('/').to_string();
            within_time_limit(state, move |s| zpb_api::missions(s, &name))
        }
        p => match page::asset(p) {
            Some(resp) if get => (resp, None),
            Some(_) => (allow("GET"), None),
            None => (error(404, "NotFoundException", &format!("nothing at {p}: see / for the planning page, /api/v1/ for the tawhiri API, /api/zpb/v1/ for zpb's")), None),
        },
    }
}
