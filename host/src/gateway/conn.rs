//! The HTTP listeners' guard against clients that would hang the
//! gateway: at most [`MAX_CONNECTIONS`] connections at once (more wait in
//! the kernel's backlog, taking no descriptor), and a connection with no
//! byte either way for [`IDLE`] is closed, so half-open connections and
//! requests whose headers or body never come end. The live streams send
//! a keep-alive well within it.

use std::pin::Pin;
use std::sync::Arc;
use std::task::{Context, Poll};
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};
use tokio::time::{Instant, Sleep};

/// The most HTTP connections one listener serves at once.
pub const MAX_CONNECTIONS: usize = 128;

/// A connection silent both ways this long is closed.
pub const IDLE: Duration = Duration::from_secs(15);

/// The keep-alive of the live streams: well within [`IDLE`].
pub const KEEP_ALIVE: Duration = Duration::from_secs(5);

/// A listener that holds at most [`MAX_CONNECTIONS`] connections.
pub struct Guarded {
    listener: TcpListener,
    permits: Arc<Semaphore>,
    idle: Duration,
}

impl Guarded {
    /// Guards `listener`, closing a connection silent for `idle`
    /// ([`IDLE`] but in tests).
    pub fn new(listener: TcpListener, idle: Duration) -> Guarded {
        Guarded {
            listener,
            permits: Arc::new(Semaphore::new(MAX_CONNECTIONS)),
            idle,
        }
    }
}

impl axum::serve::Listener for Guarded {
    type Io = Conn;
    type Addr = std::net::SocketAddr;

    async fn accept(&mut self) -> (Conn, std::net::SocketAddr) {
        loop {
            // Never fails: the semaphore is never closed.
            let Ok(permit) = self.permits.clone().acquire_owned().await else {
                continue;
            };
            match self.listener.accept().await {
                Ok((io, addr)) => {
                    let _ = io.set_nodelay(true);
                    return (Conn::new(io, permit, self.idle), addr);
                }
                // Out of descriptors, say: try again shortly, no panic.
                Err(_) => tokio::time::sleep(Duration::from_millis(50)).await,
            }
        }
    }

    fn local_addr(&self) -> std::io::Result<std::net::SocketAddr> {
        self.listener.local_addr()
    }
}

/// One guarded connection: closed after its idle limit of silence both
/// ways.
pub struct Conn {
    io: TcpStream,
    _permit: OwnedSemaphorePermit,
    limit: Duration,
    idle: Pin<Box<Sleep>>,
}

impl Conn {
    fn new(io: TcpStream, permit: OwnedSemaphorePermit, limit: Duration) -> Conn {
        Conn {
            io,
            _permit: permit,
            limit,
            idle: Box::pin(tokio::time::sleep(limit)),
        }
    }

    /// A byte went one way: the silence starts again.
    fn touch(&mut self) {
        let limit = self.limit;
        self.idle.as_mut().reset(Instant::now() + limit);
    }

    /// What a write gave: bytes written restart the silence; a client
    /// that stops reading is closed once silent too long.
    fn written(
        &mut self,
        cx: &mut Context<'_>,
        r: Poll<std::io::Result<usize>>,
    ) -> Poll<std::io::Result<usize>> {
        match r {
            Poll::Ready(Ok(n)) => {
                if n > 0 {
                    self.touch();
                }
                Poll::Ready(Ok(n))
            }
            Poll::Pending if self.silent_too_long(cx) => Poll::Ready(Err(timed_out())),
            other => other,
        }
    }

    /// Whether the connection has been silent too long (and, if not, a
    /// wake-up when it will have been).
    fn silent_too_long(&mut self, cx: &mut Context<'_>) -> bool {
        self.idle.as_mut().poll(cx).is_ready()
    }
}

fn timed_out() -> std::io::Error {
    std::io::Error::new(
        std::io::ErrorKind::TimedOut,
        "no byte either way for the idle limit",
    )
}

impl AsyncRead for Conn {
    fn poll_read(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &mut ReadBuf<'_>,
    ) -> Poll<std::io::Result<()>> {
        let before = buf.filled().len();
        match Pin::new(&mut self.io).poll_read(cx, buf) {
            Poll::Ready(Ok(())) => {
                if buf.filled().len() > before {
                    self.touch();
                }
                Poll::Ready(Ok(()))
            }
            Poll::Pending if self.silent_too_long(cx) => Poll::Ready(Err(timed_out())),
            other => other,
        }
    }
}

impl AsyncWrite for Conn {
    fn poll_write(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        buf: &[u8],
    ) -> Poll<std::io::Result<usize>> {
        let r = Pin::new(&mut self.io).poll_write(cx, buf);
        self.written(cx, r)
    }

    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.io).poll_flush(cx)
    }

    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<std::io::Result<()>> {
        Pin::new(&mut self.io).poll_shutdown(cx)
    }

    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[std::io::IoSlice<'_>],
    ) -> Poll<std::io::Result<usize>> {
        let r = Pin::new(&mut self.io).poll_write_vectored(cx, bufs);
        self.written(cx, r)
    }

    fn is_write_vectored(&self) -> bool {
        self.io.is_write_vectored()
    }
}
