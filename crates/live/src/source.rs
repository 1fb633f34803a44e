//! Telemetry in: the [`Source`] trait (raw datagrams), the UDP source, an in-memory source for
//! tests, and the lookup of a wire format by name ([`decoder_for`], [`encoder_for`]).
//!
//! A source only moves bytes; decoding, validation and counting happen in the loop
//! ([`crate::rt::Core::receive`]), so every format is counted the same way.

use crate::clock::Clock;
use crate::error::LiveError;
use crate::generic::{GenericDecoder, GenericEncoder};
use crate::telemetry::{Decoder, Encoder};
use std::collections::VecDeque;
use std::net::{SocketAddr, UdpSocket};
use std::time::Duration;

/// Largest datagram a source delivers (bytes); longer ones are cut by the socket and then fail
/// their format's length check.
pub const MAX_DATAGRAM: usize = 2048;

/// A stream of telemetry datagrams.
pub trait Source {
    /// Receive one datagram into `buf`, returning its length: at once (`wait = None`,
    /// `Ok(None)` when nothing is waiting), or waiting at most `wait` for one.
    fn recv(&mut self, buf: &mut [u8], wait: Option<Duration>) -> Result<Option<usize>, LiveError>;

    /// The sender of the datagram the last [`Source::recv`] returned, if the source knows it
    /// (the loop locks the telemetry to one sender: [`crate::rt::SenderFilter`]).
    fn last_sender(&self) -> Option<SocketAddr> {
        None
    }
}

/// The names of every input format: `generic` and the formats of [`crate::formats`].
pub fn input_names() -> Vec<&'static str> {
    let mut v = vec![crate::generic::NAME];
    v.extend(
        crate::formats::NAMES
            .iter()
            .copied()
            .filter(|n| *n != crate::generic::NAME),
    );
    v
}

/// The decoder of a format by its command-line name (`generic` or one of
/// [`crate::formats::NAMES`]); an unknown name is [`LiveError::InvalidConfig`] listing the
/// known ones.
pub fn decoder_for(name: &str) -> Result<Box<dyn Decoder>, LiveError> {
    if name == crate::generic::NAME {
        return Ok(Box::new(GenericDecoder));
    }
    crate::formats::decoder(name).ok_or_else(|| unknown_format("input", name))
}

/// The encoder of a format by name, for `mca send` (`specific_force` selects the generic
/// packet's specific-force form; the game formats write what their layout prescribes).
pub fn encoder_for(name: &str, specific_force: bool) -> Result<Box<dyn Encoder>, LiveError> {
    if name == crate::generic::NAME {
        return Ok(Box::new(GenericEncoder::new(specific_force)));
    }
    crate::formats::encoder(name).ok_or_else(|| unknown_format("format", name))
}

fn unknown_format(field: &'static str, name: &str) -> LiveError {
    LiveError::InvalidConfig {
        field,
        reason: format!(
            "unknown telemetry format `{name}` (known: {})",
            input_names().join(", ")
        ),
    }
}

/// Telemetry from a UDP socket.
#[derive(Debug)]
pub struct UdpSource {
    socket: UdpSocket,
    /// The socket's current mode: `None` non-blocking, `Some(t)` blocking with read timeout `t`.
    mode: Option<Option<Duration>>,
    from: Option<SocketAddr>,
}

impl UdpSource {
    /// Bind `addr` (`127.0.0.1:0` picks a free port, see [`UdpSource::local_addr`]).
    pub fn bind(addr: SocketAddr) -> Result<Self, LiveError> {
        let socket = UdpSocket::bind(addr).map_err(|source| LiveError::Io {
            context: format!("cannot bind UDP {addr}"),
            source,
        })?;
        Ok(Self {
            socket,
            mode: None,
            from: None,
        })
    }

    /// The address the socket is bound to.
    pub fn local_addr(&self) -> Result<SocketAddr, LiveError> {
        self.socket.local_addr().map_err(|source| LiveError::Io {
            context: "cannot read the UDP socket's address".into(),
            source,
        })
    }

    fn set_mode(&mut self, wait: Option<Duration>) -> std::io::Result<()> {
        // A zero read timeout is an error for std: wait at least 1 µs.
        let wait = wait.map(|w| w.max(Duration::from_micros(1)));
        if self.mode == Some(wait) {
            return Ok(());
        }
        match wait {
            None => self.socket.set_nonblocking(true)?,
            Some(w) => {
                self.socket.set_nonblocking(false)?;
                self.socket.set_read_timeout(Some(w))?;
            }
        }
        self.mode = Some(wait);
        Ok(())
    }
}

impl Source for UdpSource {
    fn recv(&mut self, buf: &mut [u8], wait: Option<Duration>) -> Result<Option<usize>, LiveError> {
        let io = |source| LiveError::Io {
            context: "cannot receive from the UDP socket".into(),
            source,
        };
        self.set_mode(wait).map_err(io)?;
        match self.socket.recv_from(buf) {
            Ok((n, from)) => {
                self.from = Some(from);
                Ok(Some(n))
            }
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                Ok(None)
            }
            // An ICMP "port unreachable" for an earlier send on some systems: not ours.
            Err(e) if e.kind() == std::io::ErrorKind::ConnectionRefused => Ok(None),
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => Ok(None),
            Err(e) => Err(io(e)),
        }
    }

    fn last_sender(&self) -> Option<SocketAddr> {
        self.from
    }
}

/// Datagrams from memory, for tests: each is delivered when the shared clock reaches its
/// arrival time ([`crate::clock::SimClock`]), or at once if no clock is given.
#[derive(Debug, Default)]
pub struct MemorySource {
    queue: VecDeque<(f64, Vec<u8>)>,
    clock: Option<crate::clock::SimClock>,
}

impl MemorySource {
    /// Deliver `packets` in order, each as soon as it is asked for.
    pub fn new(packets: impl IntoIterator<Item = Vec<u8>>) -> Self {
        Self {
            queue: packets.into_iter().map(|p| (0.0, p)).collect(),
            clock: None,
        }
    }

    /// Deliver each `(arrival time, datagram)` once `clock` reads at least its time (the list
    /// is sorted by arrival time first).
    pub fn timed(clock: &crate::clock::SimClock, mut packets: Vec<(f64, Vec<u8>)>) -> Self {
        packets.sort_by(|a, b| a.0.total_cmp(&b.0));
        Self {
            queue: packets.into(),
            clock: Some(clock.clone()),
        }
    }

    /// Datagrams not delivered yet.
    pub fn remaining(&self) -> usize {
        self.queue.len()
    }
}

impl Source for MemorySource {
    fn recv(&mut self, buf: &mut [u8], wait: Option<Duration>) -> Result<Option<usize>, LiveError> {
        let Some(at) = self.queue.front().map(|(t, _)| *t) else {
            if let (Some(c), Some(w)) = (&self.clock, wait) {
                c.advance(w.as_secs_f64());
            }
            return Ok(None);
        };
        if let Some(c) = &self.clock {
            let now = c.now();
            if at > now {
                match wait {
                    Some(w) if at <= now + w.as_secs_f64() => c.set(at),
                    Some(w) => {
                        c.advance(w.as_secs_f64());
                        return Ok(None);
                    }
                    None => return Ok(None),
                }
            }
        }
        let (_, p) = self.queue.pop_front().unwrap_or_default();
        let n = p.len().min(buf.len());
        buf[..n].copy_from_slice(&p[..n]);
        Ok(Some(n))
    }
}
