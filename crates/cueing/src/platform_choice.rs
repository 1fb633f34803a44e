//! Which platform a command runs: the longitudinal channel alone (surge and pitch, the paper's
//! system) or the four channels of the 6-DoF controller. One rule for `simulate`, `compare` and
//! `bench`:
//!
//! 1. `--channels` decides when given: `longitudinal` alone, or all four (`all`, or the four
//!    names). Another subset is refused (the 6-DoF controller runs its four channels together,
//!    with one certified box).
//! 2. Otherwise a `--config` decides: a 6-DoF configuration (every top-level key a channel table:
//!    `[longitudinal]`, `[lateral]`, `[vertical]`, `[yaw]`, or a 6-DoF key: `platform`, `[legs]`,
//!    `limits` as a string) runs the four channels, another the
//!    longitudinal one. A FIFO (`<(...)`) is not peeked at (what is read would be lost).
//! 3. Otherwise the recording decides: `builtin-lap`, or a CSV recording with a column of another
//!    channel (`a_y`, `a_z`, `w_roll`, `w_yaw`, `phi`, `psi`) runs the four channels; `builtin`
//!    and a recording of `t, a_x, w_pitch[, theta]` the longitudinal one.
//!
//! ```
//! use mca_cueing::Channel;
//! use mca_cueing::platform_choice::{Platform, choose};
//!
//! assert_eq!(choose(&[], &[], &["builtin"])?, Platform::Longitudinal);
//! assert_eq!(choose(&[], &[], &["builtin-lap"])?, Platform::SixDof);
//! assert_eq!(choose(&Channel::ALL, &[], &["builtin"])?, Platform::SixDof);
//! assert!(choose(&[Channel::Lateral], &[], &[]).is_err());
//! # Ok::<(), mca_cueing::CueingError>(())
//! ```

use crate::config::CueingConfig;
use crate::error::CueingError;
use crate::sixdof::SixDofConfig;
use crate::{Channel, input};
use std::io::Read;
use std::path::Path;

/// The platform a command runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    /// The longitudinal channel alone.
    Longitudinal,
    /// The four channels of the 6-DoF controller.
    SixDof,
}

impl Platform {
    /// The built-in drive a command runs when no `--scenario` is given: the 35 s longitudinal
    /// drive, or the 85 s 6-DoF lap.
    pub fn default_drive(self) -> &'static str {
        match self {
            Platform::Longitudinal => "builtin",
            Platform::SixDof => "builtin-lap",
        }
    }

    /// Its name in messages: `6-DoF` or `longitudinal`.
    pub fn name(self) -> &'static str {
        match self {
            Platform::SixDof => "6-DoF",
            Platform::Longitudinal => "longitudinal",
        }
    }

    /// The text of `mca simulate [--channels all] --write-config`: the default configuration of
    /// the platform as TOML, after comment lines saying what it is.
    pub fn default_config_toml(self) -> String {
        match self {
            Platform::SixDof => format!(
                "# mca simulate --channels all --write-config: the default 6-DoF configuration \
                 (docs/six-dof-cli.md).\n# Every channel is a cueing configuration \
                 (docs/cueing.md); the position limits of the\n# four channels form a box \
                 certified against the hexapod's leg strokes.\n{}",
                SixDofConfig::default().to_toml_string()
            ),
            Platform::Longitudinal => format!(
                "# mca simulate --write-config: the default longitudinal configuration \
                 (CueingConfig::default(), docs/cueing.md).\n{}",
                CueingConfig::default().to_toml_string()
            ),
        }
    }
}

/// The motion columns of the lateral, vertical and yaw channels.
const OTHER_COLUMNS: [&str; 6] = ["a_y", "a_z", "w_roll", "w_yaw", "phi", "psi"];

/// Bytes read to find a recording's header (comment lines first).
const HEADER_BYTES: u64 = 64 * 1024;

/// Whether a 6-DoF configuration: every top-level key a channel table or a 6-DoF key
/// (`platform`, `[legs]`, `limits` as a string). A FIFO or `<(...)` (not a
/// regular file) is not read here — what is read from it would be gone for the command — and
/// does not decide (`false`: `--channels all` says it).
///
/// # Errors
/// [`CueingError::ConfigFile`] (the file does not read within the input cap) or
/// [`CueingError::NotToml`].
pub fn is_six_dof_config(path: &Path) -> Result<bool, CueingError> {
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return Ok(false);
    }
    let cap = input::max_input_bytes(input::MAX_CONFIG_BYTES);
    let text = input::read_bounded_string(path, "configuration", cap).map_err(|e| {
        CueingError::ConfigFile {
            path: path.display().to_string(),
            source: Box::new(e),
        }
    })?;
    SixDofConfig::is_six_dof_toml(&text).map_err(|_| CueingError::NotToml {
        path: path.display().to_string(),
    })
}

/// Whether a CSV recording has a column of the lateral, vertical or yaw channel (its header,
/// the first line that is not a `#` comment, within the first 64 KiB). A FIFO or another file
/// that is not a regular file does not decide (`false`).
///
/// # Errors
/// [`CueingError::RecordingHeader`]: the file does not open or read.
pub fn recording_has_other_channels(path: &Path) -> Result<bool, CueingError> {
    // A FIFO or `<(...)` cannot be peeked at without losing what is read: only a regular file
    // decides by its columns.
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
        return Ok(false);
    }
    let failed = |what: &'static str| {
        move |source| CueingError::RecordingHeader {
            path: path.display().to_string(),
            what,
            source,
        }
    };
    let f = std::fs::File::open(path).map_err(failed("cannot open"))?;
    let mut bytes = Vec::new();
    f.take(HEADER_BYTES)
        .read_to_end(&mut bytes)
        .map_err(failed("cannot read"))?;
    let head = String::from_utf8_lossy(&bytes);
    let Some(header) = head
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
    else {
        return Ok(false);
    };
    Ok(header
        .split(',')
        .map(str::trim)
        .any(|c| OTHER_COLUMNS.contains(&c)))
}

/// The platform of a command (see the module docs): `channels` as given (empty: not given),
/// the `--config` files, the drives (`builtin`, `builtin-lap` or files).
///
/// # Errors
/// [`CueingError::ChannelSubset`], [`CueingError::MixedConfigs`], or a file's
/// ([`is_six_dof_config`], [`recording_has_other_channels`]).
pub fn choose(
    channels: &[Channel],
    configs: &[&Path],
    drives: &[&str],
) -> Result<Platform, CueingError> {
    if !channels.is_empty() {
        let mut set = channels.to_vec();
        set.sort();
        set.dedup();
        return match set.as_slice() {
            [Channel::Longitudinal] => Ok(Platform::Longitudinal),
            s if s.len() == Channel::ALL.len() => Ok(Platform::SixDof),
            _ => Err(CueingError::ChannelSubset {
                channels: set.iter().map(|c| c.name()).collect::<Vec<_>>().join(","),
            }),
        };
    }
    let mut kinds = Vec::new();
    for p in configs {
        kinds.push((is_six_dof_config(p)?, *p));
    }
    if let Some((six, first)) = kinds.first() {
        if let Some((_, other)) = kinds.iter().find(|(s, _)| s != six) {
            return Err(CueingError::MixedConfigs {
                first: first.display().to_string(),
                other: other.display().to_string(),
            });
        }
        return Ok(if *six {
            Platform::SixDof
        } else {
            Platform::Longitudinal
        });
    }
    for d in drives {
        let six = match *d {
            "builtin" => false,
            "builtin-lap" => true,
            f => recording_has_other_channels(Path::new(f))?,
        };
        if six {
            return Ok(Platform::SixDof);
        }
    }
    Ok(Platform::Longitudinal)
}

/// The platform of a command with one drive, and that drive (`--scenario`, else the
/// platform's [`Platform::default_drive`]); `channels` as `--channels` gives them (each value
/// a list).
///
/// # Errors
/// [`choose`]'s.
pub fn choose_one(
    channels: &[Vec<Channel>],
    config: Option<&Path>,
    scenario: Option<&str>,
) -> Result<(Platform, String), CueingError> {
    let channels: Vec<Channel> = channels.iter().flatten().copied().collect();
    let configs: Vec<&Path> = config.into_iter().collect();
    let given: Vec<&str> = scenario.into_iter().collect();
    let chosen = choose(&channels, &configs, &given)?;
    let drive = scenario.map_or_else(|| chosen.default_drive().to_string(), str::to_string);
    Ok((chosen, drive))
}

/// `--channels`: `all`, or one channel's name (comma-separated or repeated values each give
/// one).
///
/// # Errors
/// A message naming the value and the channels.
pub fn parse_channels(s: &str) -> Result<Vec<Channel>, String> {
    if s == "all" {
        return Ok(Channel::ALL.to_vec());
    }
    Channel::ALL
        .into_iter()
        .find(|c| c.name() == s)
        .map(|c| vec![c])
        .ok_or_else(|| {
            format!("{s:?}: the channels are longitudinal, lateral, vertical, yaw (or all)")
        })
}
