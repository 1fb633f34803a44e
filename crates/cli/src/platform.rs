//! Which platform a command runs ([`mca_cueing::platform_choice`]: `--channels`, else a
//! `--config`, else the drives decide), and `--write-config`.

use anyhow::{Context, Result};
pub use mca_cueing::platform_choice::{
    Platform, choose_one, parse_channels as parse_channel, recording_has_other_channels,
};
use std::path::Path;

/// `--write-config FILE`: the platform's default configuration as TOML
/// ([`Platform::default_config_toml`]), never over an existing file.
pub fn write_default_config(path: &Path, platform: Platform) -> Result<i32> {
    use std::io::Write;
    let mut f = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(path)
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::AlreadyExists {
                anyhow::anyhow!(
                    "--write-config {} already exists; refusing to replace it (remove it or \
                     choose another name)",
                    path.display()
                )
            } else {
                anyhow::Error::new(e).context(format!("cannot create {}", path.display()))
            }
        })?;
    f.write_all(platform.default_config_toml().as_bytes())
        .with_context(|| format!("cannot write {}", path.display()))?;
    let name = platform.name();
    println!(
        "wrote the default {name} configuration to {}",
        path.display()
    );
    Ok(crate::status::OK)
}
