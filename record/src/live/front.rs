//! The live view's front door: the listener on the user's address, in front of the
//! Foxglove server on an internal loopback port.
//!
//! The Foxglove SDK's server negotiates the subprotocols `foxglove.sdk.v1` and
//! `foxglove.sdk.v1.1` only. `foxglove.websocket.v1` is the same protocol under its
//! earlier name (same JSON messages, same binary opcodes), and it is the one that
//! `@foxglove/ws-protocol`'s `FoxgloveClient` offers (Lichtblick, older Foxglove
//! Studio builds). Each connection here reads the client's HTTP upgrade request (at most
//! [`MAX_HEAD`] bytes, within [`HEAD_TIMEOUT`]); a client that offers
//! `foxglove.websocket.v1` and neither `foxglove.sdk.*` subprotocol is forwarded as
//! `foxglove.sdk.v1`, and the server's answer is named back `foxglove.websocket.v1`.
//! Every other request goes through unchanged. Then the bytes are copied both ways.
//!
//! Nothing here is on the simulation thread: the tasks run on the live view's tokio
//! runtime, and a stalled client only fills socket buffers, behind which the Foxglove
//! server drops that client's oldest messages.

use std::io;
use std::net::SocketAddr;
use std::time::Duration;

use tokio::io::{AsyncRead, AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::watch;
use tokio::task::JoinSet;

/// The subprotocol's earlier name, accepted here and forwarded as [`SDK_V1`].
pub const WEBSOCKET_V1: &str = "foxglove.websocket.v1";
/// The subprotocols the Foxglove server negotiates itself.
const SDK_V1: &str = "foxglove.sdk.v1";
const SDK_V1_1: &str = "foxglove.sdk.v1.1";
/// The longest HTTP head read from a client (or from the server), in bytes.
pub const MAX_HEAD: usize = 16 * 1024;
/// How long a client may take to send its upgrade request.
pub const HEAD_TIMEOUT: Duration = Duration::from_secs(10);
/// How long the open connections have to close once the run has stopped the server.
const DRAIN: Duration = Duration::from_millis(500);

const TOO_LARGE: &[u8] =
    b"HTTP/1.1 431 Request Header Fields Too Large\r\nConnection: close\r\nContent-Length: 0\r\n\r\n";

/// Why one connection ended before it was proxied (the connection is closed; the run
/// goes on).
#[derive(Debug, thiserror::Error)]
pub enum ConnError {
    /// The HTTP head was longer than [`MAX_HEAD`].
    #[error("the HTTP head is longer than {MAX_HEAD} bytes")]
    TooLarge,
    /// The HTTP head did not end within [`HEAD_TIMEOUT`].
    #[error("no complete HTTP head within {HEAD_TIMEOUT:?}")]
    Timeout,
    /// The peer closed before its HTTP head ended.
    #[error("the {peer} closed before its HTTP head ended")]
    Closed { peer: &'static str },
    /// A socket operation failed.
    #[error("{op}: {source}")]
    Io {
        op: &'static str,
        #[source]
        source: io::Error,
    },
}

fn io_err(op: &'static str) -> impl FnOnce(io::Error) -> ConnError {
    move |source| ConnError::Io { op, source }
}

/// The accept loop: runs until `stop` changes, then gives the open connections
/// [`DRAIN`] to end and aborts the rest.
pub async fn accept(listener: TcpListener, inner: SocketAddr, mut stop: watch::Receiver<bool>) {
    let mut conns = JoinSet::new();
    loop {
        tokio::select! {
            got = listener.accept() => match got {
                Ok((client, _)) => {
                    conns.spawn(serve(client, inner));
                }
                // out of descriptors, a connection reset while queued: wait, go on
                Err(_) => tokio::time::sleep(Duration::from_millis(20)).await,
            },
            Some(_) = conns.join_next(), if !conns.is_empty() => {}
            _ = stop.changed() => break,
        }
    }
    drop(listener);
    let _ = tokio::time::timeout(DRAIN, async { while conns.join_next().await.is_some() {} }).await;
    conns.abort_all();
}

/// One client: its head (rewritten if it speaks the earlier name), the server's
/// answer (renamed back), then bytes both ways until either side closes.
pub async fn serve(mut client: TcpStream, inner: SocketAddr) -> Result<(), ConnError> {
    let _ = client.set_nodelay(true);
    let mut buf = Vec::with_capacity(1024);
    let head = match read_head(&mut client, &mut buf, "client").await {
        Err(ConnError::TooLarge) => {
            let _ = client.write_all(TOO_LARGE).await;
            return Err(ConnError::TooLarge);
        }
        other => other?,
    };
    let mut server = TcpStream::connect(inner).await.map_err(io_err("connect to the Foxglove server"))?;
    let _ = server.set_nodelay(true);
    match legacy_request(&buf[..head]) {
        Some(request) => {
            server.write_all(&request).await.map_err(io_err("forward the request"))?;
            server.write_all(&buf[head..]).await.map_err(io_err("forward the request"))?;
            buf.clear();
            let head = read_head(&mut server, &mut buf, "server").await?;
            client.write_all(&legacy_response(&buf[..head])).await.map_err(io_err("answer the client"))?;
            client.write_all(&buf[head..]).await.map_err(io_err("answer the client"))?;
        }
        None => server.write_all(&buf).await.map_err(io_err("forward the request"))?,
    }
    tokio::io::copy_bidirectional(&mut client, &mut server).await.map_err(io_err("copy"))?;
    Ok(())
}

/// Reads into `buf` until it holds a whole HTTP head; returns the head's length (with
/// its blank line). Bytes after it (the start of the stream) stay in `buf`.
async fn read_head<R: AsyncRead + Unpin>(r: &mut R, buf: &mut Vec<u8>, peer: &'static str) -> Result<usize, ConnError> {
    let reading = async {
        let mut chunk = [0u8; 2048];
        loop {
            let room = (MAX_HEAD - buf.len()).min(chunk.len());
            if room == 0 {
                return Err(ConnError::TooLarge);
            }
            let n = r.read(&mut chunk[..room]).await.map_err(io_err("read the HTTP head"))?;
            if n == 0 {
                return Err(ConnError::Closed { peer });
            }
            let from = buf.len().saturating_sub(3);
            buf.extend_from_slice(&chunk[..n]);
            if let Some(i) = buf[from..].windows(4).position(|w| w == b"\r\n\r\n") {
                return Ok(from + i + 4);
            }
        }
    };
    tokio::time::timeout(HEAD_TIMEOUT, reading).await.map_err(|_| ConnError::Timeout)?
}

/// The head's lines (without their CRLF; the last is the empty line before the body).
fn lines(head: &[u8]) -> impl Iterator<Item = &[u8]> {
    head.strip_suffix(b"\r\n").unwrap_or(head).split(|&b| b == b'\n').map(|l| l.strip_suffix(b"\r").unwrap_or(l))
}

/// The value of a header line named `name` (case-insensitive), if it is one.
fn header<'a>(line: &'a [u8], name: &str) -> Option<&'a [u8]> {
    let colon = line.iter().position(|&b| b == b':')?;
    line[..colon].trim_ascii().eq_ignore_ascii_case(name.as_bytes()).then(|| line[colon + 1..].trim_ascii())
}

const PROTOCOL: &str = "sec-websocket-protocol";

/// The request rewritten to offer `foxglove.sdk.v1`, if it offers
/// `foxglove.websocket.v1` and none of the server's own subprotocols; `None` to forward
/// it as it is.
pub fn legacy_request(head: &[u8]) -> Option<Vec<u8>> {
    let offered: Vec<&[u8]> = lines(head)
        .filter_map(|l| header(l, PROTOCOL))
        .flat_map(|v| v.split(|&b| b == b','))
        .map(<[u8]>::trim_ascii)
        .collect();
    let ours = offered.iter().any(|t| *t == SDK_V1.as_bytes() || *t == SDK_V1_1.as_bytes());
    if ours || !offered.contains(&WEBSOCKET_V1.as_bytes()) {
        return None;
    }
    Some(replace_protocol(head, SDK_V1))
}

/// The server's answer with its subprotocol named `foxglove.websocket.v1` (a 101 that
/// negotiated `foxglove.sdk.v1`); any other answer as it is.
pub fn legacy_response(head: &[u8]) -> Vec<u8> {
    let switching = lines(head).next().is_some_and(|status| status.split(|&b| b == b' ').nth(1) == Some(b"101"));
    let v1 = lines(head).filter_map(|l| header(l, PROTOCOL)).any(|v| v == SDK_V1.as_bytes());
    if switching && v1 {
        replace_protocol(head, WEBSOCKET_V1)
    } else {
        head.to_vec()
    }
}

/// `head` with its `Sec-WebSocket-Protocol` lines replaced by one offering `value`.
fn replace_protocol(head: &[u8], value: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(head.len() + 16);
    let mut written = false;
    for line in lines(head) {
        if header(line, PROTOCOL).is_some() {
            if written {
                continue;
            }
            written = true;
            out.extend_from_slice(b"Sec-WebSocket-Protocol: ");
            out.extend_from_slice(value.as_bytes());
        } else {
            out.extend_from_slice(line);
        }
        out.extend_from_slice(b"\r\n");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn request(protocols: &[&str]) -> Vec<u8> {
        let mut r = String::from("GET / HTTP/1.1\r\nHost: 127.0.0.1:8765\r\nUpgrade: websocket\r\n");
        for p in protocols {
            r.push_str(&format!("sec-websocket-protocol: {p}\r\n"));
        }
        r.push_str("Sec-WebSocket-Version: 13\r\n\r\n");
        r.into_bytes()
    }

    #[test]
    fn the_earlier_name_is_forwarded_as_sdk_v1() {
        let out = legacy_request(&request(&["foxglove.websocket.v1"])).expect("rewritten");
        let text = String::from_utf8(out).expect("utf-8");
        assert_eq!(
            text,
            "GET / HTTP/1.1\r\nHost: 127.0.0.1:8765\r\nUpgrade: websocket\r\n\
             Sec-WebSocket-Protocol: foxglove.sdk.v1\r\nSec-WebSocket-Version: 13\r\n\r\n"
        );
        assert!(legacy_request(&request(&["other", "foxglove.websocket.v1"])).is_some());
        assert!(legacy_request(&request(&["other, foxglove.websocket.v1 ,x"])).is_some());
    }

    #[test]
    fn every_other_request_goes_through_unchanged() {
        for offered in [
            &["foxglove.sdk.v1"][..],
            &["foxglove.websocket.v1, foxglove.sdk.v1.1"],
            &["foxglove.websocket.v1", "foxglove.sdk.v1"],
            &["foxglove.websocket.v10"],
            &[],
        ] {
            assert_eq!(legacy_request(&request(offered)), None, "{offered:?}");
        }
    }

    #[test]
    fn the_answer_is_named_back() {
        let ok = b"HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nsec-websocket-protocol: foxglove.sdk.v1\r\n\r\n";
        let text = String::from_utf8(legacy_response(ok)).expect("utf-8");
        assert_eq!(
            text,
            "HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n\r\n"
        );
        let refused = b"HTTP/1.1 400 Bad Request\r\ncontent-length: 0\r\n\r\n";
        assert_eq!(legacy_response(refused), refused.to_vec());
    }

    #[tokio::test]
    async fn a_head_is_bounded() {
        let (mut a, mut b) = tokio::io::duplex(64 * 1024);
        a.write_all(&vec![b'x'; MAX_HEAD + 10]).await.expect("write");
        let mut buf = Vec::new();
        assert!(matches!(read_head(&mut b, &mut buf, "client").await, Err(ConnError::TooLarge)));
        assert_eq!(buf.len(), MAX_HEAD);

        let (mut a, mut b) = tokio::io::duplex(1024);
        a.write_all(b"GET / HTTP/1.1\r\nA: b\r\n\r\n\x81\x00").await.expect("write");
        let mut buf = Vec::new();
        let n = read_head(&mut b, &mut buf, "client").await.expect("head");
        assert_eq!(&buf[n..], b"\x81\x00");
    }
}
