//! A small HTTP/1.1 server for one page, bound to the loopback interface only (127.0.0.1).
//!
//! `std::net` is enough: the server answers `GET /` (and `/index.html`) with the page,
//! `GET /scene.json` with the scene, and anything else with 404, one connection at a time with
//! `Connection: close`. A web framework or `tiny_http` would add dependencies for nothing the
//! page needs. A client that sends nothing is dropped after a read timeout, a request head over
//! 16 KiB is refused with 431, so no client can hold the server.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::time::Duration;

use crate::ViewerError;

/// Largest request head read.
const MAX_HEAD: usize = 16 * 1024;
/// How long a connection may stay silent.
const READ_TIMEOUT: Duration = Duration::from_secs(10);

/// A page server bound to `127.0.0.1`.
#[derive(Debug)]
pub struct Server {
    listener: TcpListener,
    page: String,
    scene_json: String,
}

impl Server {
    /// Binds `127.0.0.1:port` (`port` 0: a free port, see [`Server::local_addr`]) for `page`
    /// and its scene JSON.
    pub fn bind(port: u16, page: String, scene_json: String) -> Result<Server, ViewerError> {
        let listener = TcpListener::bind((Ipv4Addr::LOCALHOST, port))?;
        Ok(Server {
            listener,
            page,
            scene_json,
        })
    }

    /// The bound address.
    pub fn local_addr(&self) -> Result<SocketAddr, ViewerError> {
        Ok(self.listener.local_addr()?)
    }

    /// The page's URL.
    pub fn url(&self) -> Result<String, ViewerError> {
        Ok(format!("http://{}/", self.local_addr()?))
    }

    /// Serves until the process ends (errors of single connections are ignored).
    pub fn serve_forever(&self) -> Result<(), ViewerError> {
        loop {
            self.serve_one()?;
        }
    }

    /// Accepts and answers one connection. Errors: accept failed. A client that misbehaves
    /// only loses its own connection.
    pub fn serve_one(&self) -> Result<(), ViewerError> {
        let (stream, _) = self.listener.accept()?;
        let _ = self.answer(stream);
        Ok(())
    }

    fn answer(&self, mut stream: TcpStream) -> std::io::Result<()> {
        stream.set_read_timeout(Some(READ_TIMEOUT))?;
        let head = match read_head(&mut stream)? {
            Some(h) => h,
            None => {
                return respond(
                    &mut stream,
                    "431 Request Header Fields Too Large",
                    "text/plain",
                    b"request head too large\n",
                    true,
                )
            }
        };
        let request_line = head.lines().next().unwrap_or("");
        let mut parts = request_line.split_whitespace();
        let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or(""));
        let body_wanted = method == "GET";
        if method != "GET" && method != "HEAD" {
            return respond(
                &mut stream,
                "405 Method Not Allowed",
                "text/plain",
                b"only GET and HEAD\n",
                body_wanted,
            );
        }
        let path = target.split('?').next().unwrap_or("");
        match path {
            "/" | "/index.html" => respond(
                &mut stream,
                "200 OK",
                "text/html; charset=utf-8",
                self.page.as_bytes(),
                body_wanted,
            ),
            "/scene.json" => respond(
                &mut stream,
                "200 OK",
                "application/json",
                self.scene_json.as_bytes(),
                body_wanted,
            ),
            _ => respond(
                &mut stream,
                "404 Not Found",
                "text/plain",
                b"not found\n",
                body_wanted,
            ),
        }
    }
}

/// The request head up to the blank line; `None` when it exceeds [`MAX_HEAD`].
fn read_head(stream: &mut TcpStream) -> std::io::Result<Option<String>> {
    let mut reader = BufReader::new(stream.take(MAX_HEAD as u64 + 1));
    let mut head = String::new();
    loop {
        let mut line = String::new();
        let n = reader.read_line(&mut line)?;
        if n == 0 {
            break;
        }
        head.push_str(&line);
        if head.len() > MAX_HEAD {
            return Ok(None);
        }
        if line == "\r\n" || line == "\n" {
            break;
        }
    }
    Ok(Some(head))
}

fn respond(
    stream: &mut TcpStream,
    status: &str,
    content_type: &str,
    body: &[u8],
    with_body: bool,
) -> std::io::Result<()> {
    let head = format!(
        "HTTP/1.1 {status}\r\nContent-Type: {content_type}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    if with_body {
        stream.write_all(body)?;
    }
    stream.flush()
}
