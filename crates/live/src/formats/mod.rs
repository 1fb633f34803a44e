//! Telemetry wire formats whose byte layouts are public.
//!
//! | name (`--input`, `--format`) | simulator | packet |
//! |---|---|---|
//! | `outsim` | Live for Speed, `OutSim Opts 0`, `OutSim ID 0` | `OutSimPack`, 64 bytes |
//! | `outsim:id` | Live for Speed, `OutSim Opts 0`, `OutSim ID` ≠ 0 | `OutSimPack` with the ID, 68 bytes |
//! | `outsim2` | Live for Speed, `OutSim Opts 1ff` | `OutSimPack2`, 280 bytes; `outsim2:<hex>` for other options |
//! | `f1` | EA Sports / Codemasters F1 23, F1 24, F1 25 | `PacketMotionData`, 1349 bytes (other packet ids ignored) |
//! | `xplane` | X-Plane 12, data output | `DATA` with sets 4, 16, 17 (and 1) |
//! | `xplane11` | X-Plane 11, data output | the same, set 16 in X-Plane 11's order and unit |
//! | `forza` | Forza Motorsport 7, Forza Horizon 4/5, Forza Motorsport (2023), Data Out | `Sled` 232, `Dash` 311, Horizon 324, Motorsport 331 bytes |
//! | `beamng` | BeamNG.drive, MotionSim | `BNG1`, 88 bytes |
//! | `dirt` | DiRT Rally, DiRT Rally 2.0, DiRT 4, `extradata="3"` | 66 `f32`, 264 bytes |
//!
//! Each decoder converts to the body axes and units of docs/model.md §8 ([`Telemetry`]); each
//! encoder is its inverse, for `mca send` standing in for the game. The layouts, their sources
//! and the conversions are in each module and in `docs/live-formats.md`.
//!
//! No decoder allocates on a packet it accepts; a refused packet's [`LiveError::Malformed`]
//! message is the only allocation. Encoders write into the caller's buffer.
//!
//! [`LiveError::Malformed`]: crate::LiveError::Malformed
//! [`Telemetry`]: crate::Telemetry

pub mod beamng;
pub mod dirt;
pub mod f1;
pub mod forza;
mod frame;
pub mod outsim;
pub(crate) mod wire;
pub mod xplane;

pub use beamng::{BeamNgDecoder, BeamNgEncoder, MOTIONSIM_LEN, MOTIONSIM_MAGIC};
pub use dirt::{DIRT_LEN, DirtDecoder, DirtEncoder};
pub use f1::{CAR_MOTION_LEN, CARS, F1Decoder, F1Encoder, HEADER_LEN as F1_HEADER_LEN, MOTION_LEN};
pub use forza::{
    DASH_LEN, ForzaDecoder, ForzaEncoder, HORIZON_LEN, MOTORSPORT_LEN, SLED_LEN as FORZA_SLED_LEN,
};
pub use outsim::{
    MAIN_LEN, OSO_ALL, OSO_DISTANCE, OSO_DRIVE, OSO_EXTRA_1, OSO_HEADER, OSO_ID, OSO_INPUTS,
    OSO_MAIN, OSO_TIME, OSO_WHEELS, OUTSIM_ID_LEN, OUTSIM_LEN, OutSim2Decoder, OutSim2Encoder,
    OutSimDecoder, OutSimEncoder, outsim2_len,
};
pub use xplane::{
    RECORD_LEN as XPLANE_RECORD_LEN, SET_ANGULAR_VELOCITIES, SET_G_LOAD, SET_PITCH_ROLL_HEADING,
    SET_TIMES, XPlaneDecoder, XPlaneEncoder, XPlaneVersion,
};

use crate::telemetry::{Decoder, Encoder};

/// The format names as on the command line. `outsim2` also takes its `OutSim Opts` as
/// `outsim2:<hex>` (e.g. `outsim2:d` for header, time and main only).
pub const NAMES: &[&str] = &[
    "outsim",
    "outsim:id",
    "outsim2",
    "f1",
    "xplane",
    "xplane11",
    "forza",
    "beamng",
    "dirt",
];

/// The `OutSim Opts` of an `outsim2` or `outsim2:<hex>` name; `None` for another name or
/// options that are not hexadecimal.
fn outsim2_opts(name: &str) -> Option<u32> {
    if name == "outsim2" {
        return Some(OSO_ALL);
    }
    let hex = name.strip_prefix("outsim2:")?;
    let hex = hex.strip_prefix("0x").unwrap_or(hex);
    u32::from_str_radix(hex, 16).ok()
}

/// The decoder of a format name (see [`NAMES`]); `None` if the name is unknown, or an
/// `outsim2:<hex>` whose options lack `OSO_MAIN` or are not LFS's.
pub fn decoder(name: &str) -> Option<Box<dyn Decoder>> {
    Some(match name {
        "outsim" => Box::new(OutSimDecoder::new()),
        "outsim:id" => Box::new(OutSimDecoder::with_id()),
        "f1" => Box::new(F1Decoder::new()),
        "xplane" => Box::new(XPlaneDecoder::new(XPlaneVersion::V12)),
        "xplane11" => Box::new(XPlaneDecoder::new(XPlaneVersion::V11)),
        "forza" => Box::new(ForzaDecoder::new()),
        "beamng" => Box::new(BeamNgDecoder::new()),
        "dirt" => Box::new(DirtDecoder::new()),
        _ => Box::new(OutSim2Decoder::new(outsim2_opts(name)?).ok()?),
    })
}

/// The encoder of a format name (see [`NAMES`]); `None` as for [`decoder`].
pub fn encoder(name: &str) -> Option<Box<dyn Encoder>> {
    Some(match name {
        "outsim" => Box::new(OutSimEncoder::new()),
        "outsim:id" => Box::new(OutSimEncoder::with_id(1)),
        "f1" => Box::new(F1Encoder::new()),
        "xplane" => Box::new(XPlaneEncoder::new(XPlaneVersion::V12)),
        "xplane11" => Box::new(XPlaneEncoder::new(XPlaneVersion::V11)),
        "forza" => Box::new(ForzaEncoder::new()),
        "beamng" => Box::new(BeamNgEncoder::new()),
        "dirt" => Box::new(DirtEncoder::new()),
        _ => Box::new(OutSim2Encoder::new(outsim2_opts(name)?).ok()?),
    })
}
