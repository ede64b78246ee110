//! The errors hyper answers itself, before any handler runs — a request line or header it
//! cannot parse (400), a URL over 64 KiB (414), headers too large (431) — in the API's one
//! JSON shape instead of a bare status (issue 16 item 7). hyper offers no hook for these,
//! so the listener's connections recognise its automatic answer (the first bytes of a
//! write: one of these status lines, `content-length: 0`, no content type — the router's
//! own errors always carry one) and send the JSON answer in its place.

use std::io;
use std::net::SocketAddr;
use std::pin::Pin;
use std::task::{ready, Context, Poll};

use axum::serve::Listener;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};

use super::error::MAX_URI_BYTES;

/// The TCP listener whose connections rewrite hyper's automatic error answers.
pub struct JsonParseErrors(pub TcpListener);

impl Listener for JsonParseErrors {
    type Io = Connection;
    type Addr = SocketAddr;

    async fn accept(&mut self) -> (Self::Io, Self::Addr) {
        let (inner, addr) = Listener::accept(&mut self.0).await;
        (
            Connection {
                inner,
                pending: Vec::new(),
            },
            addr,
        )
    }

    fn local_addr(&self) -> io::Result<Self::Addr> {
        self.0.local_addr()
    }
}

/// One accepted connection; `pending` is the JSON answer not yet written out.
pub struct Connection {
    inner: TcpStream,
    pending: Vec<u8>,
}

/// The JSON answer for a write that is hyper's automatic error answer, if it is one.
fn json_answer(buf: &[u8]) -> Option<Vec<u8>> {
    let answers: [(&[u8], u16, String); 3] = [
        (
            b"HTTP/1.1 400 Bad Request\r\n",
            400,
            "the request is not HTTP/1.1 the server can read (request line or a header)".into(),
        ),
        (
            b"HTTP/1.1 414 URI Too Long\r\n",
            414,
            format!("the URL is over 64 KiB; at most {MAX_URI_BYTES} bytes are read"),
        ),
        (
            b"HTTP/1.1 431 Request Header Fields Too Large\r\n",
            431,
            "the request's headers are too large".into(),
        ),
    ];
    let (_, status, message) = answers
        .into_iter()
        .find(|(line, ..)| buf.starts_with(line))?;
    let end = buf.windows(4).position(|w| w == b"\r\n\r\n")?;
    let head = String::from_utf8_lossy(&buf[..end + 2]).to_ascii_lowercase();
    if !head.contains("\r\ncontent-length: 0\r\n") || head.contains("\r\ncontent-type:") {
        return None;
    }
    let body = serde_json::to_vec(&homeward_wire::ApiError { status, message }).ok()?;
    let status_line = String::from_utf8_lossy(&buf[..buf.iter().position(|&b| b == b'\r')?]);
    let mut out = format!(
        "{status_line}\r\ncontent-type: application/json\r\ncontent-length: {}\r\nconnection: close\r\n\r\n",
        body.len()
    )
    .into_bytes();
    out.extend(body);
    Some(out)
}

impl Connection {
    fn poll_pending(&mut self, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        while !self.pending.is_empty() {
            let n = ready!(Pin::new(&mut self.inner).poll_write(cx, &self.pending))?;
            if n == 0 {
                return Poll::Ready(Err(io::ErrorKind::WriteZero.into()));
            }
            self.pending.drain(..n);
        }
        Poll::Ready(Ok(()))
    }
}

impl AsyncRead for Connection {
    fn poll_read(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().inner).poll_read(cx, buf)
    }
}

impl AsyncWrite for Connection {
    fn poll_write(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        ready!(this.poll_pending(cx))?;
        if let Some(answer) = json_answer(buf) {
            // Taken whole; written out by this and the next write, flush or shutdown.
            this.pending = answer;
            if let Poll::Ready(Err(e)) = this.poll_pending(cx) {
                return Poll::Ready(Err(e));
            }
            return Poll::Ready(Ok(buf.len()));
        }
        Pin::new(&mut this.inner).poll_write(cx, buf)
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        ready!(this.poll_pending(cx))?;
        Pin::new(&mut this.inner).poll_flush(cx)
    }

    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        ready!(this.poll_pending(cx))?;
        Pin::new(&mut this.inner).poll_shutdown(cx)
    }

    // Not vectored: hyper then writes a head as one buffer, which `json_answer` can see whole.
    fn is_write_vectored(&self) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_hypers_bare_answers_are_rewritten() {
        let bare = b"HTTP/1.1 414 URI Too Long\r\ncontent-length: 0\r\ndate: Sat, 19 Dec 2026 22:00:00 GMT\r\n\r\n";
        let json = String::from_utf8(json_answer(bare).unwrap()).unwrap();
        assert!(json.starts_with("HTTP/1.1 414 URI Too Long\r\n"), "{json}");
        let body: homeward_wire::ApiError =
            serde_json::from_str(json.split("\r\n\r\n").nth(1).unwrap()).unwrap();
        assert_eq!(body.status, 414);
        let ours = b"HTTP/1.1 414 URI Too Long\r\ncontent-type: application/json\r\ncontent-length: 0\r\n\r\n";
        assert!(json_answer(ours).is_none());
        let with_body = b"HTTP/1.1 400 Bad Request\r\ncontent-length: 12\r\n\r\n";
        assert!(json_answer(with_body).is_none());
        assert!(json_answer(b"HTTP/1.1 200 OK\r\ncontent-length: 0\r\n\r\n").is_none());
    }
}
