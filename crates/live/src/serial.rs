//! The serial sink: the platform controller on a serial port (USB-serial adapters of SMC3,
//! AASD servo boards, knaufinator's ESP32), through the `serialport` crate.
//!
//! The same encoder layer as the UDP sink ([`OutputFormat::encode`]); a serial line is a byte
//! stream without datagram boundaries, so only the encodings that delimit themselves are
//! written: the COBS frame (`--output cobs`, closed by `0x00`) and a text template (which should
//! end with its controller's terminator, e.g. `\n` or SimTools' `X`). The binary pose and legs
//! packets are refused here.
//!
//! **The link's capacity is checked at the start.** A serial port carries `baud / 10` bytes a
//! second (8N1: a start bit, eight data bits, a stop bit); a longest frame of `n` bytes at `f`
//! steps a second needs `10·n·f ≤ baud`, or the port's buffer fills and every frame arrives
//! later than the one before. [`check_capacity`] refuses such a rate, naming the baud rate that
//! would carry it (the COBS frame, 15 bytes, takes 500 Hz at 115200 baud with 35 % to spare;
//! the default text template, up to 37 bytes, takes 250 Hz at 115200 and 500 Hz from 230400).
//!
//! **A write that does not finish in time** (the port's timeout, see [`SerialSink::open`]) is
//! counted as a send error like a refused datagram; the part of a COBS frame that did go out
//! is then closed by an extra `0x00` before the next frame, so the controller drops it (a
//! frame of the wrong length) rather than reading it glued to the next one.

use crate::error::LiveError;
use crate::sink::{OutputFormat, PlatformOutput, Sink};
use std::io::Write;
use std::time::Duration;

pub use serialport::SerialPort;
#[cfg(unix)]
pub use serialport::TTYPort;

/// Bits on the line per byte (8N1).
pub const BITS_PER_BYTE: u32 = 10;

/// Refuse a rate the link cannot carry: `BITS_PER_BYTE · max_len · rate_hz > baud`.
pub fn check_capacity(format: &OutputFormat, baud: u32, rate_hz: f64) -> Result<(), LiveError> {
    let n = format.max_len();
    let need = f64::from(BITS_PER_BYTE) * n as f64 * rate_hz;
    if need > f64::from(baud) {
        return Err(LiveError::InvalidConfig {
            field: "to",
            reason: format!(
                "{baud} baud carries {:.0} frames of {n} bytes a second, fewer than the loop's \
                 {rate_hz} Hz: use a baud rate of at least {:.0} (e.g. 230400, 460800, 921600 \
                 where the controller supports it) or a shorter frame (--output cobs, a shorter \
                 --template or --range)",
                f64::from(baud) / (f64::from(BITS_PER_BYTE) * n as f64),
                need.ceil()
            ),
        });
    }
    Ok(())
}

/// Sends each step as one frame in a self-delimiting [`OutputFormat`] on a serial port.
pub struct SerialSink {
    port: Box<dyn serialport::SerialPort>,
    format: OutputFormat,
    buf: Vec<u8>,
    /// The last write failed part-way: close the partial frame first.
    broken: bool,
}

impl std::fmt::Debug for SerialSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SerialSink")
            .field("port", &self.port.name())
            .field("format", &self.format)
            .finish()
    }
}

impl SerialSink {
    /// Open `path` (`/dev/ttyUSB0`, `/dev/ttyACM0`, `COM3`, a pseudo-terminal) at `baud`, 8N1,
    /// no flow control, for frames in `format`; a write that has not finished after
    /// `write_timeout` fails (counted by the loop). The binary pose and legs packets are
    /// refused: they need a datagram.
    pub fn open(
        path: &str,
        baud: u32,
        format: OutputFormat,
        write_timeout: Duration,
    ) -> Result<Self, LiveError> {
        if !format.is_framed() {
            return Err(LiveError::InvalidConfig {
                field: "output",
                reason: "the binary pose and legs packets need a datagram (UDP) around them; \
                         on a serial port use --output cobs or --output text"
                    .into(),
            });
        }
        if baud == 0 {
            return Err(LiveError::InvalidConfig {
                field: "to",
                reason: format!("serial port {path}: the baud rate must be above 0"),
            });
        }
        let port = serialport::new(path, baud)
            .data_bits(serialport::DataBits::Eight)
            .parity(serialport::Parity::None)
            .stop_bits(serialport::StopBits::One)
            .flow_control(serialport::FlowControl::None)
            .timeout(write_timeout)
            .open()
            .map_err(|e| LiveError::Io {
                context: format!("cannot open serial port {path} at {baud} baud"),
                source: e.into(),
            })?;
        Ok(Self::from_port(port, format))
    }

    /// A sink on a port already open (tests: one end of [`TTYPort::pair`]).
    pub fn from_port(port: Box<dyn serialport::SerialPort>, format: OutputFormat) -> Self {
        Self {
            port,
            format,
            buf: Vec::with_capacity(1024),
            broken: false,
        }
    }

    /// The encoding written.
    pub fn format(&self) -> &OutputFormat {
        &self.format
    }
}

impl Sink for SerialSink {
    fn send(&mut self, out: &PlatformOutput) -> Result<(), LiveError> {
        self.format.encode(out, &mut self.buf);
        if self.broken && matches!(self.format, OutputFormat::Cobs(_)) {
            self.port
                .write_all(&[0])
                .map_err(|source| LiveError::SerialWrite { source })?;
        }
        self.broken = false;
        self.port.write_all(&self.buf).map_err(|source| {
            self.broken = true;
            LiveError::SerialWrite { source }
        })
    }
}
