//! A minimal HTTP/1.1 exchange on one connection: read one request within size and time limits,
//! write one response, close. The request line and headers are parsed by `httparse` (hyper's
//! parser); everything that bounds the work is here.
//!
//! Why not a server crate: the synchronous ones that fit (tiny_http 0.12, the base of rouille) read
//! each connection on a thread of their own with no upper bound on the threads, read a header line of
//! any length into memory and set no read timeout, and none of that can be changed from outside; each
//! contradicts a limit this server must hold (a bounded worker pool, request size limits, a time
//! limit). Connections are closed after one exchange (`Connection: close`): chase software sends a
//! request every few seconds at most, and keep-alive would let idle clients hold workers.

use std::io::{Read, Write};
use std::net::TcpStream;
use std::time::Duration;

/// Limits on one request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Request line and headers together, bytes.
    pub header_bytes: usize,
    /// Body, bytes (a request's `Content-Length`).
    pub body_bytes: usize,
    /// The longest wait for the next bytes of the request, and for the client to take the response.
    pub io_timeout: Duration,
}

impl Default for Limits {
    fn default() -> Self {
        Self { header_bytes: 16 * 1024, body_bytes: 1024 * 1024, io_timeout: Duration::from_secs(10) }
    }
}

/// Most headers a request may have.
const MAX_HEADERS: usize = 64;

/// One request.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    pub method: String,
    /// The path, percent-decoding not applied (routes are plain ASCII).
    pub path: String,
    /// The query string's pairs, decoded, in order (a name may repeat).
    pub query: Vec<(String, String)>,
    /// Header names in lower case.
    pub headers: Vec<(String, String)>,
    pub body: Vec<u8>,
}

impl Request {
    /// The first header of this (lower-case) name.
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str())
    }
}

/// Why no request could be read; each but `Closed` is answered with its status.
#[derive(Debug, Clone, PartialEq)]
pub enum ReadError {
    /// The client closed the connection or sent nothing in time before the request began.
    Closed,
    /// Not an HTTP/1.x request (400).
    Malformed(Malformed),
    /// Request line and headers over the limit (431).
    HeadersTooLarge(usize),
    /// A body over the limit (413).
    BodyTooLarge { length: usize, limit: usize },
    /// A body without `Content-Length` (411).
    LengthRequired,
    /// The request stopped arriving (408).
    Timeout,
}

/// How a request is not HTTP/1.x.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Malformed {
    #[error("{0}")]
    Syntax(httparse::Error),
    #[error("incomplete request")]
    Incomplete,
    #[error("Content-Length `{0}` is not a number of bytes")]
    ContentLength(String),
    #[error("the body ended before its Content-Length")]
    BodyEnded,
}

impl ReadError {
    /// The status and message to answer with (`None`: close silently).
    pub fn answer(&self) -> Option<(u16, String)> {
        match self {
            ReadError::Closed => None,
            ReadError::Malformed(why) => Some((400, format!("not an HTTP/1.1 request: {why}"))),
            ReadError::HeadersTooLarge(limit) => {
                Some((431, format!("the request line and headers exceed {limit} bytes")))
            }
            ReadError::BodyTooLarge { length, limit } => {
                Some((413, format!("the body is {length} bytes; at most {limit} bytes are accepted")))
            }
            ReadError::LengthRequired => {
                Some((411, "a request body needs a Content-Length header (chunked bodies are not accepted)".into()))
            }
            ReadError::Timeout => Some((408, "the request did not arrive in time".into())),
        }
    }
}

fn io_error(e: &std::io::Error, started: bool) -> ReadError {
    match e.kind() {
        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut if started => ReadError::Timeout,
        _ => ReadError::Closed,
    }
}

/// Reads one request from `stream` (whose read timeout the caller has set to `limits.io_timeout`).
pub fn read_request(stream: &mut TcpStream, limits: &Limits) -> Result<Request, ReadError> {
    let mut buf = vec![0u8; limits.header_bytes];
    let mut filled = 0;
    let (head_len, method, target, headers) = loop {
        if filled == buf.len() {
            return Err(ReadError::HeadersTooLarge(limits.header_bytes));
        }
        let n = stream.read(&mut buf[filled..]).map_err(|e| io_error(&e, filled > 0))?;
        if n == 0 {
            return Err(if filled == 0 { ReadError::Closed } else { ReadError::Malformed(Malformed::Incomplete) });
        }
        filled += n;
        let mut slots = [httparse::EMPTY_HEADER; MAX_HEADERS];
        let mut req = httparse::Request::new(&mut slots);
        match req.parse(&buf[..filled]) {
            Ok(httparse::Status::Complete(len)) => {
                let headers = req
                    .headers
                    .iter()
                    .map(|h| (h.name.to_ascii_lowercase(), String::from_utf8_lossy(h.value).trim().to_string()))
                    .collect::<Vec<_>>();
                break (len, req.method.unwrap_or("").to_string(), req.path.unwrap_or("").to_string(), headers);
            }
            Ok(httparse::Status::Partial) => continue,
            Err(httparse::Error::TooManyHeaders) => return Err(ReadError::HeadersTooLarge(limits.header_bytes)),
            Err(e) => return Err(ReadError::Malformed(Malformed::Syntax(e))),
        }
    };
    let header = |name: &str| headers.iter().find(|(n, _)| n == name).map(|(_, v)| v.as_str());
    if header("transfer-encoding").is_some() {
        return Err(ReadError::LengthRequired);
    }
    let length = match header("content-length") {
        None => 0,
        Some(v) => v.parse::<usize>().map_err(|_| ReadError::Malformed(Malformed::ContentLength(v.to_string())))?,
    };
    if length > limits.body_bytes {
        return Err(ReadError::BodyTooLarge { length, limit: limits.body_bytes });
    }
    let mut body = buf[head_len..filled].to_vec();
    body.truncate(length);
    if body.len() < length {
        let start = body.len();
        body.resize(length, 0);
        stream.read_exact(&mut body[start..]).map_err(|e| match io_error(&e, true) {
            ReadError::Closed => ReadError::Malformed(Malformed::BodyEnded),
            other => other,
        })?;
    }
    let (path, query) = match target.split_once('?') {
        Some((p, q)) => (p.to_string(), q),
        None => (target.clone(), ""),
    };
    let query = form_urlencoded::parse(query.as_bytes()).map(|(k, v)| (k.into_owned(), v.into_owned())).collect();
    Ok(Request { method, path, query, headers, body })
}

/// A response: status, content type, extra headers, body.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    pub status: u16,
    pub content_type: &'static str,
    pub headers: Vec<(&'static str, String)>,
    pub body: Vec<u8>,
}

impl Response {
    pub fn new(status: u16, content_type: &'static str, body: impl Into<Vec<u8>>) -> Self {
        Self { status, content_type, headers: Vec::new(), body: body.into() }
    }

    pub fn json(status: u16, value: &serde_json::Value) -> Self {
        Self::new(status, "application/json", serde_json::to_vec(value).expect("JSON values serialise"))
    }

    pub fn with_header(mut self, name: &'static str, value: impl Into<String>) -> Self {
        self.headers.push((name, value.into()));
        self
    }
}

fn reason(status: u16) -> &'static str {
    match status {
        200 => "OK",
        400 => "Bad Request",
        404 => "Not Found",
        405 => "Method Not Allowed",
        408 => "Request Timeout",
        411 => "Length Required",
        413 => "Content Too Large",
        415 => "Unsupported Media Type",
        431 => "Request Header Fields Too Large",
        500 => "Internal Server Error",
        501 => "Not Implemented",
        503 => "Service Unavailable",
        _ => "",
    }
}

/// Writes `r` (without its body for a HEAD request) and closes the connection: the write side first,
/// then whatever the client still sends is read and dropped for a moment, so that a client whose
/// request was refused unread still receives the answer (a close with unread data resets the
/// connection).
pub fn write_response(stream: &mut TcpStream, r: &Response, head_only: bool) {
    let mut head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nConnection: close\r\nCache-Control: no-store\r\n",
        r.status,
        reason(r.status),
        r.content_type,
        r.body.len()
    );
    for (name, value) in &r.headers {
        head.push_str(&format!("{name}: {value}\r\n"));
    }
    head.push_str("\r\n");
    let body: &[u8] = if head_only { &[] } else { &r.body };
    let sent = stream.write_all(head.as_bytes()).and_then(|_| stream.write_all(body)).and_then(|_| stream.flush());
    if sent.is_ok() {
        let _ = stream.shutdown(std::net::Shutdown::Write);
        let _ = stream.set_read_timeout(Some(Duration::from_millis(500)));
        let mut sink = [0u8; 4096];
        let mut left: usize = 4 * 1024 * 1024;
        while let Ok(n @ 1..) = stream.read(&mut sink) {
            left = left.saturating_sub(n);
            if left == 0 {
                break;
            }
        }
    }
}
