//! `rotometer healthcheck [--bind ADDR]`: exits 0 when the server at ADDR answers
//! `GET /healthz` with 200, 1 otherwise — for a container's health check.
//!
//! Why a subcommand: the slim runtime image has no curl or wget, and Docker runs a
//! `CMD-SHELL` check with `/bin/sh` (dash), which has no `/dev/tcp`; the binary itself is the
//! one tool the image is sure to hold. One HTTP/1.0 GET over `std::net::TcpStream` is all it
//! takes, so no HTTP client crate is pulled into the binary for it.

use anyhow::{Context, bail};
use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::time::Duration;

/// Arguments of `rotometer healthcheck`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Address the server listens on (as `serve --bind`); an unspecified address such as
    /// `0.0.0.0` is checked on the loopback interface.
    #[arg(long, env = "ROTOMETER_BIND", default_value = "127.0.0.1:8080")]
    pub bind: String,
    /// Seconds to wait for the connection and for the answer.
    #[arg(long, default_value_t = 5.0)]
    pub timeout_s: f64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let addr = target(&args.bind)?;
    let timeout = Duration::from_secs_f64(args.timeout_s.clamp(0.1, 600.0));
    let status = get_status(addr, timeout).with_context(|| format!("GET http://{addr}/healthz"))?;
    if status != 200 {
        bail!("GET http://{addr}/healthz answered {status}");
    }
    println!("ok");
    Ok(())
}

/// The address to connect to for a bind address: `0.0.0.0` / `::` become the loopback.
fn target(bind: &str) -> anyhow::Result<SocketAddr> {
    let mut addr = bind
        .to_socket_addrs()
        .with_context(|| format!("--bind {bind:?} is not an address"))?
        .next()
        .with_context(|| format!("--bind {bind:?} resolves to no address"))?;
    if addr.ip().is_unspecified() {
        addr.set_ip(if addr.is_ipv4() {
            std::net::Ipv4Addr::LOCALHOST.into()
        } else {
            std::net::Ipv6Addr::LOCALHOST.into()
        });
    }
    Ok(addr)
}

/// The status code of `GET /healthz` (HTTP/1.0: the server closes after the answer).
fn get_status(addr: SocketAddr, timeout: Duration) -> anyhow::Result<u16> {
    let mut stream = TcpStream::connect_timeout(&addr, timeout)?;
    stream.set_read_timeout(Some(timeout))?;
    stream.set_write_timeout(Some(timeout))?;
    write!(stream, "GET /healthz HTTP/1.0\r\nHost: {addr}\r\n\r\n")?;
    // The status line is all that is needed; read a bounded head of the answer.
    let mut head = Vec::with_capacity(64);
    stream.take(1024).read_to_end(&mut head)?;
    parse_status(&head)
}

/// The code of an HTTP status line (`HTTP/1.x 200 OK`).
fn parse_status(head: &[u8]) -> anyhow::Result<u16> {
    let line = head.split(|&b| b == b'\n').next().unwrap_or_default();
    let text = String::from_utf8_lossy(line);
    let mut parts = text.split_whitespace();
    match (parts.next(), parts.next().map(str::parse::<u16>)) {
        (Some(v), Some(Ok(code))) if v.starts_with("HTTP/") => Ok(code),
        _ => bail!("not an HTTP answer: {:?}", text.trim_end()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unspecified_bind_addresses_are_checked_on_loopback() {
        assert_eq!(target("0.0.0.0:8080").unwrap().to_string(), "127.0.0.1:8080");
        assert_eq!(target("[::]:9").unwrap().to_string(), "[::1]:9");
        assert_eq!(target("10.1.2.3:80").unwrap().to_string(), "10.1.2.3:80");
        assert!(target("no-port").is_err());
    }

    #[test]
    fn status_lines_are_read_and_anything_else_refused() {
        assert_eq!(parse_status(b"HTTP/1.1 200 OK\r\ncontent-length: 2\r\n").unwrap(), 200);
        assert_eq!(parse_status(b"HTTP/1.0 503 Service Unavailable\r\n").unwrap(), 503);
        assert!(parse_status(b"").is_err());
        assert!(parse_status(b"SSH-2.0-OpenSSH\r\n").is_err());
        assert!(parse_status(b"HTTP/1.1 OK\r\n").is_err());
    }
}
