//! The test rig of `mca bench-live`: a stand-in game ([`spawn_game`]: a drive sent as generic
//! telemetry at its own rate) and a stand-in platform ([`Platform`]: a UDP socket or a
//! pseudo-terminal pair on this machine counting what arrives), so that the real-time loop can
//! be timed end to end on localhost.
//!
//! ```no_run
//! use mca_live::bench_rig::{Platform, game_drive, spawn_game};
//! use mca_live::sink::OutputFormat;
//! use std::sync::Arc;
//! use std::sync::atomic::{AtomicBool, Ordering};
//!
//! let done = Arc::new(AtomicBool::new(false));
//! let mut platform = Platform::udp(done.clone())?;
//! let mut sink = platform.sink(OutputFormat::Pose)?;
//! let game = spawn_game(game_drive(false, 100.0)?, 5.0, "127.0.0.1:4444".parse()?, done.clone());
//! // … the loop reads 127.0.0.1:4444 and writes to `sink` …
//! done.store(true, Ordering::SeqCst);
//! let sent = game.join().expect("the game's thread")?;
//! let (got, bad) = platform.finish();
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::error::LiveError;
use crate::replay::{SendOptions, send_scenario};
use crate::rt::SpinClock;
use crate::sink::{OutputFormat, Sink, UdpSink};
use crate::source::encoder_for;
use mca_cueing::Recording;
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

/// Builds the sink that writes to the platform once the encoding is known.
type SinkOf = Box<dyn FnOnce(OutputFormat) -> Result<Box<dyn Sink>, LiveError>>;

fn os(what: &'static str) -> impl FnOnce(std::io::Error) -> LiveError {
    move |source| LiveError::Os { what, source }
}

/// The stand-in platform: a listener thread counting the outputs that arrive (`received`) and,
/// on a COBS serial line, the frames of another length than a pose frame's (`bad`), until the
/// `done` flag it was made with is set.
pub struct Platform {
    /// Where the loop sends: the UDP address, or the pseudo-terminal with its baud rate.
    pub to: String,
    listener: JoinHandle<()>,
    received: Arc<AtomicU64>,
    bad: Arc<AtomicU64>,
    sink_of: Option<SinkOf>,
}

impl std::fmt::Debug for Platform {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Platform").field("to", &self.to).finish()
    }
}

impl Platform {
    /// A UDP socket on localhost counting the datagrams that arrive.
    ///
    /// # Errors
    /// [`LiveError::Os`]: the socket does not open.
    pub fn udp(done: Arc<AtomicBool>) -> Result<Self, LiveError> {
        let platform = UdpSocket::bind("127.0.0.1:0").map_err(os("bind the platform's socket"))?;
        platform
            .set_read_timeout(Some(Duration::from_millis(50)))
            .map_err(os("set the platform socket's timeout"))?;
        let to = platform
            .local_addr()
            .map_err(os("read the platform socket's address"))?;
        let received = Arc::new(AtomicU64::new(0));
        let count = received.clone();
        let listener = std::thread::spawn(move || {
            let mut buf = [0u8; 2048];
            loop {
                match platform.recv(&mut buf) {
                    Ok(_) => {
                        count.fetch_add(1, Ordering::Relaxed);
                    }
                    Err(_) if done.load(Ordering::SeqCst) => break,
                    Err(_) => {}
                }
            }
        });
        let sink_of: SinkOf =
            Box::new(move |f| Ok(Box::new(UdpSink::new(to, f)?) as Box<dyn Sink>));
        Ok(Self {
            to: to.to_string(),
            listener,
            received,
            bad: Arc::new(AtomicU64::new(0)),
            sink_of: Some(sink_of),
        })
    }

    /// A pseudo-terminal pair whose slave the loop opens by its path, as a device at `baud`
    /// (a write given one step of `dt`), and a thread reading the master end, counting the
    /// frames (COBS: each `0x00`-delimited frame, one of another length than a pose frame's
    /// as bad; text: each line). Unix only.
    ///
    /// # Errors
    /// An encoding other than COBS or text; a pair that does not open.
    #[cfg(unix)]
    pub fn pty(
        format: &OutputFormat,
        baud: u32,
        dt: f64,
        done: Arc<AtomicBool>,
    ) -> Result<Self, LiveError> {
        use crate::serial::{SerialPort, SerialSink, TTYPort};
        let cobs = match format {
            OutputFormat::Cobs(_) => true,
            OutputFormat::Text(..) => false,
            _ => {
                return Err(LiveError::Arguments {
                    reason: "--serial-pty needs --output cobs or --output text".into(),
                });
            }
        };
        let (mut master, slave) = TTYPort::pair().map_err(|e| LiveError::Io {
            context: "cannot open a pseudo-terminal pair".into(),
            source: e.into(),
        })?;
        let path = slave.name().ok_or_else(|| LiveError::Os {
            what: "name the pseudo-terminal's slave",
            source: std::io::Error::other("the pseudo-terminal's slave has no path"),
        })?;
        master
            .set_timeout(Duration::from_millis(50))
            .map_err(|e| LiveError::Os {
                what: "set the pseudo-terminal's timeout",
                source: e.into(),
            })?;
        let (received, bad) = (Arc::new(AtomicU64::new(0)), Arc::new(AtomicU64::new(0)));
        let counts = (received.clone(), bad.clone());
        let listener = std::thread::spawn(move || {
            let _keep_open = slave;
            read_frames(&mut master, cobs, &counts.0, &counts.1, &done);
        });
        let p = path.clone();
        let sink_of: SinkOf = Box::new(move |f| {
            Ok(
                Box::new(SerialSink::open(&p, baud, f, Duration::from_secs_f64(dt))?)
                    as Box<dyn Sink>,
            )
        });
        Ok(Self {
            to: format!("{path} (pseudo-terminal, {baud} baud)"),
            listener,
            received,
            bad,
            sink_of: Some(sink_of),
        })
    }

    /// Without a Unix pseudo-terminal: refused.
    ///
    /// # Errors
    /// Always.
    #[cfg(not(unix))]
    pub fn pty(_: &OutputFormat, _: u32, _: f64, _: Arc<AtomicBool>) -> Result<Self, LiveError> {
        Err(LiveError::Arguments {
            reason: "--serial-pty needs a Unix pseudo-terminal".into(),
        })
    }

    /// The sink that writes `format` to this platform (taken once).
    ///
    /// # Errors
    /// The sink's: the socket or port does not open; a second call.
    pub fn sink(&mut self, format: OutputFormat) -> Result<Box<dyn Sink>, LiveError> {
        let sink_of = self.sink_of.take().ok_or_else(|| LiveError::Arguments {
            reason: "the bench's platform sink is taken once".into(),
        })?;
        sink_of(format)
    }

    /// Wait for the listener (after `done` was set) and return what it counted:
    /// `(received, bad)`.
    pub fn finish(self) -> (u64, u64) {
        let _ = self.listener.join();
        (
            self.received.load(Ordering::Relaxed),
            self.bad.load(Ordering::Relaxed),
        )
    }
}

/// Read `port` until `done` and a read times out, counting each frame in `received` (a COBS
/// frame of another length than a pose frame's in `bad` instead).
#[cfg(unix)]
fn read_frames(
    port: &mut impl std::io::Read,
    cobs: bool,
    received: &AtomicU64,
    bad: &AtomicU64,
    done: &AtomicBool,
) {
    let mut buf = [0u8; 4096];
    let mut frame = 0usize;
    let count = |frame: &mut usize| {
        if cobs && *frame != crate::sink::COBS_PAYLOAD_LEN + 1 {
            bad.fetch_add(1, Ordering::Relaxed);
        } else {
            received.fetch_add(1, Ordering::Relaxed);
        }
        *frame = 0;
    };
    loop {
        match port.read(&mut buf) {
            Ok(n) => {
                for &b in &buf[..n] {
                    match (cobs, b) {
                        (true, 0) | (false, b'\n') => count(&mut frame),
                        _ => frame += 1,
                    }
                }
            }
            Err(_) if done.load(Ordering::SeqCst) => break,
            Err(_) => {}
        }
    }
}

/// The stand-in game's drive: the built-in 6-DoF lap (the longitudinal drive for a
/// longitudinal controller) at the telemetry `rate` (Hz).
///
/// # Errors
/// The drive's (a rate whose sample time the built-in drives refuse).
pub fn game_drive(longitudinal: bool, rate: f64) -> Result<Recording, LiveError> {
    Ok(if longitudinal {
        Recording::builtin(1.0 / rate)?
    } else {
        Recording::builtin_lap(1.0 / rate)?
    })
}

/// The stand-in game: `drive` sent as generic telemetry to `listen` at its own rate, repeated
/// to outlast `duration` (s), until `done` (also after a Ctrl-C); the thread returns the
/// packets it sent.
pub fn spawn_game(
    drive: Recording,
    duration: f64,
    listen: SocketAddr,
    done: Arc<AtomicBool>,
) -> JoinHandle<Result<u64, LiveError>> {
    let repeat = (duration / drive.duration()).ceil() as u32 + 1;
    std::thread::spawn(move || -> Result<u64, LiveError> {
        let sock = UdpSocket::bind("127.0.0.1:0").map_err(os("bind the game's socket"))?;
        let mut enc = encoder_for("generic", false)?;
        let mut clock = SpinClock::new(Duration::from_micros(200));
        let r = send_scenario(
            &drive,
            enc.as_mut(),
            &sock,
            listen,
            &mut clock,
            &SendOptions {
                speed: 1.0,
                repeat,
                duration: None,
            },
            &done,
        )?;
        Ok(r.packets)
    })
}
