//! The error type of `mca-live`.

use thiserror::Error;

/// Everything that can go wrong in the live I/O: a packet that cannot be decoded, a socket that
/// cannot be opened, a configuration that does not validate, or an error of the cueing library.
///
/// A bad packet is never a panic: the decoder returns one of these, the loop counts it and drops
/// the packet.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum LiveError {
    /// A packet is shorter than its format requires.
    #[error("{format} packet of {len} bytes is truncated: the format needs {expected}")]
    Truncated {
        /// The wire format (`"generic"`, `"outsim"`, …).
        format: &'static str,
        /// Bytes received.
        len: usize,
        /// Bytes the format needs.
        expected: usize,
    },
    /// A packet has the right length but its content is not of the format (a wrong magic
    /// number, an unknown packet kind, a length field that disagrees with the datagram).
    #[error("{format} packet is malformed: {detail}")]
    Malformed {
        /// The wire format.
        format: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// A packet carries a version of the format this decoder does not speak.
    #[error("{format} packet has version {version}, this decoder speaks {supported}")]
    UnsupportedVersion {
        /// The wire format.
        format: &'static str,
        /// Version found in the packet.
        version: u32,
        /// Versions this decoder accepts, e.g. `"1"` or `"2019–2024"`.
        supported: &'static str,
    },
    /// The packets are of another format, version or set of options than the one configured
    /// (e.g. X-Plane 12 data read as X-Plane 11's, an `OutSimPack2` read as the classic pack):
    /// decoding them would give wrong motion. `fix` names the option that resolves it. The loop
    /// counts it, and after a few in a row returns the platform to neutral and stops.
    #[error("{format} packets do not match the configured input: {fix}")]
    Misconfigured {
        /// The wire format configured.
        format: &'static str,
        /// What the packets are and the option that reads them.
        fix: &'static str,
    },
    /// A decoded field is NaN or infinite.
    #[error("{format} packet field `{field}` is not finite ({value})")]
    NonFinite {
        /// The wire format.
        format: &'static str,
        /// The field's name in the format's documentation.
        field: &'static str,
        /// The value decoded.
        value: f64,
    },
    /// A configuration value (an address, a rate, a template, a range) is invalid.
    #[error("invalid live configuration `{field}`: {reason}")]
    InvalidConfig {
        /// The option or field.
        field: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// A socket or file operation failed.
    #[error("{context}")]
    Io {
        /// What was being done, e.g. `"cannot bind UDP 127.0.0.1:4444"`.
        context: String,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Sending a datagram failed (built without allocating: the loop may meet it every step).
    #[error("cannot send to {to}")]
    Send {
        /// The destination.
        to: std::net::SocketAddr,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// Writing a frame to the serial port failed or timed out (built without allocating: the
    /// loop may meet it every step; the port is named at start).
    #[error("cannot write to the serial port")]
    SerialWrite {
        /// The underlying I/O error (`TimedOut`: the port did not take the frame in time).
        #[source]
        source: std::io::Error,
    },
    /// Options of a live command that are out of range or do not go together (`--duration`,
    /// `--channels` against `--config`, `--template` without `--output text`, …); `reason`
    /// names the option and what it needs.
    #[error("{reason}")]
    Arguments {
        /// The message, naming the option.
        reason: String,
    },
    /// The value of `option` (`--to`, `--range`, `--template`, `--baud`) was refused by the
    /// check in `source`.
    #[error("{option}")]
    Option {
        /// The option, e.g. `"--range"`.
        option: &'static str,
        /// Why its value was refused.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A configuration file of `mca live` (`--config`, `--washout-config`) did not read;
    /// `context` names the file and how it was read.
    #[error("{context}")]
    Config {
        /// The file and the reading, e.g. `"--config live.toml"`.
        context: String,
        /// The reader's error.
        #[source]
        source: mca_cueing::CueingError,
    },
    /// An operation of the system failed while setting up the bench's stand-in game or
    /// platform (`what`); the message is the system's.
    #[error("{source}")]
    Os {
        /// What was being done, e.g. `"bind the platform's UDP socket"`.
        what: &'static str,
        /// The system's error.
        #[source]
        source: std::io::Error,
    },
    /// A thread of a live command (`what`: the bench's stand-in game, `sender`) panicked.
    #[error("{what} thread panicked")]
    ThreadPanicked {
        /// The thread.
        what: &'static str,
    },
    /// A report could not be written as JSON (`what`: e.g. the bench's `--json` line).
    #[error("cannot write {what} as JSON")]
    Json {
        /// The report.
        what: &'static str,
        /// serde's error.
        #[source]
        source: serde_json::Error,
    },
    /// The cueing library reported an error (configuration, controller, envelope).
    #[error(transparent)]
    Cueing(#[from] mca_cueing::CueingError),
}
