//! Every error the API answers is JSON `{"error": {"code", "message"}}`: the
//! handlers' own errors are ([`crate::ApiError`]), and this module makes the rest so —
//! the answers axum and the layers make themselves (405 method not allowed, 408 from
//! the body timeout, ...) by a response middleware, and the answers hyper writes itself
//! for requests it cannot parse (400, 414 URI too long, 431 headers too large) by
//! [`ParseErrorsAsJson`], a wrapper of the connection's byte stream.

use axum::body::Body;
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::Response;
use std::pin::Pin;
use std::task::{Context, Poll, ready};
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};

/// The code of an error status the handlers do not make themselves.
pub(crate) fn code_of(status: StatusCode) -> &'static str {
    match status.as_u16() {
        400 => "malformed",
        401 => "unauthorized",
        403 => "forbidden",
        404 => "not-found",
        405 => "method-not-allowed",
        408 => "timeout",
        411 => "length-required",
        413 => "too-large",
        414 => "uri-too-long",
        415 => "unsupported-media-type",
        422 => "rejected",
        429 => "rate-limited",
        431 => "headers-too-large",
        503 => "unavailable",
        s if s >= 500 => "internal",
        _ => "error",
    }
}

fn json_body(status: StatusCode, message: &str) -> String {
    serde_json::json!({ "error": { "code": code_of(status), "message": message } }).to_string()
}

/// A response middleware: an error answer that is not JSON already becomes the JSON
/// error of its status, its text (if any) the message.
pub async fn json_errors(response: Response) -> Response {
    let status = response.status();
    let is_json = response
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.starts_with("application/json"));
    if !(status.is_client_error() || status.is_server_error()) || is_json {
        return response;
    }
    let (mut parts, body) = response.into_parts();
    let text = axum::body::to_bytes(body, 64 << 10)
        .await
        .map(|b| String::from_utf8_lossy(&b).trim().to_string())
        .unwrap_or_default();
    let reason = status.canonical_reason().unwrap_or("error");
    let message = match (status.as_u16(), text.is_empty()) {
        (405, _) => {
            "this method is not allowed on this path (the Allow header lists those that are)".into()
        }
        (_, true) => reason.to_lowercase(),
        (_, false) => text,
    };
    let body = json_body(status, &message);
    parts.headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    parts.headers.remove(header::CONTENT_LENGTH);
    Response::from_parts(parts, Body::from(body))
}

/// The JSON answer for hyper's own error `status`, if it is one hyper writes.
fn replacement(status: u16) -> Option<Vec<u8>> {
    let (status, message) = match status {
        400 => (StatusCode::BAD_REQUEST, "the request is not valid HTTP/1.1"),
        414 => (
            StatusCode::URI_TOO_LONG,
            "the request's URI is longer than this host reads",
        ),
        431 => (
            StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
            "the request's headers are larger, or more, than this host reads",
        ),
        _ => return None,
    };
    let body = json_body(status, message);
    Some(
        format!(
            "HTTP/1.1 {} {}\r\ncontent-type: application/json\r\ncontent-length: {}\r\nconnection: close\r\n\r\n{body}",
            status.as_u16(),
            status.canonical_reason().unwrap_or(""),
            body.len()
        )
        .into_bytes(),
    )
}

/// Whether `buf` is the head of one of hyper's automatic, bodiless error answers
/// (`HTTP/1.1 431 ...` with `content-length: 0`); its status. The API's own error
/// answers always have a JSON body, so they never match.
fn hyper_error(buf: &[u8]) -> Option<u16> {
    let head = buf.strip_prefix(b"HTTP/1.1 ")?;
    let status: u16 = std::str::from_utf8(head.get(..3)?).ok()?.parse().ok()?;
    let end = buf.windows(4).position(|w| w == b"\r\n\r\n")?;
    let lower = buf[..end].to_ascii_lowercase();
    let empty = lower.windows(19).any(|w| w == b"\r\ncontent-length: 0");
    (empty && end + 4 == buf.len()).then_some(status)
}

/// A connection's byte stream that replaces hyper's bodiless parse-error answers
/// (400, 414, 431) with JSON ones; everything else passes through. hyper writes each
/// such answer in one write (it flattens head and body, the stream not being
/// vectored).
pub struct ParseErrorsAsJson<IO> {
    inner: IO,
    /// Replacement bytes still to write.
    pending: Vec<u8>,
}

impl<IO> ParseErrorsAsJson<IO> {
    /// Wraps `inner`.
    pub fn new(inner: IO) -> Self {
        ParseErrorsAsJson {
            inner,
            pending: Vec::new(),
        }
    }
}

impl<IO: AsyncWrite + Unpin> ParseErrorsAsJson<IO> {
    fn drain(&mut self, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        while !self.pending.is_empty() {
            let n = ready!(Pin::new(&mut self.inner).poll_write(cx, &self.pending))?;
            if n == 0 {
                return Poll::Ready(Err(std::io::ErrorKind::WriteZero.into()));
            }
            self.pending.drain(..n);
        }
        Poll::Ready(Ok(()))
    }
}

impl<IO: AsyncRead + Unpin> AsyncRead for ParseErrorsAsJson<IO> {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.inner).poll_read(cx, buf)
    }
}

impl<IO: AsyncWrite + Unpin> AsyncWrite for ParseErrorsAsJson<IO> {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        ready!(self.drain(cx))?;
        if let Some(bytes) = hyper_error(buf).and_then(replacement) {
            self.pending = bytes;
            // Written as far as it goes now; the rest on flush.
            let _ = self.drain(cx)?;
            return Poll::Ready(Ok(buf.len()));
        }
        Pin::new(&mut self.inner).poll_write(cx, buf)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        ready!(self.drain(cx))?;
        Pin::new(&mut self.inner).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        ready!(self.drain(cx))?;
        Pin::new(&mut self.inner).poll_shutdown(cx)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_hyper_s_bodiless_error_heads_are_replaced() {
        let auto =
            b"HTTP/1.1 431 Request Header Fields Too Large\r\ncontent-length: 0\r\ndate: x\r\n\r\n";
        assert_eq!(hyper_error(auto), Some(431));
        let ours = b"HTTP/1.1 400 Bad Request\r\ncontent-type: application/json\r\ncontent-length: 12\r\n\r\n{\"error\":{}}";
        assert_eq!(hyper_error(ours), None);
        assert_eq!(
            hyper_error(b"HTTP/1.1 200 OK\r\ncontent-length: 0\r\n\r\n"),
            Some(200)
        );
        assert_eq!(replacement(200), None, "only 400, 414 and 431");
        let r = String::from_utf8(replacement(414).unwrap()).unwrap();
        assert!(r.starts_with("HTTP/1.1 414 URI Too Long\r\n"), "{r}");
        let body = r.split("\r\n\r\n").nth(1).unwrap();
        let v: serde_json::Value = serde_json::from_str(body).unwrap();
        assert_eq!(v["error"]["code"], "uri-too-long");
        assert!(r.contains(&format!("content-length: {}\r\n", body.len())));
    }
}
