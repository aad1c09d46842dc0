//! `throng import-sb3`: the authors' SB3 checkpoint → throng's checkpoint folder.

use super::args::ImportSb3Args;
use crate::rl::checkpoint::default_import_dir;
use crate::rl::{DeviceKind, import_sb3};
use anyhow::Context;

/// Runs the command.
///
/// # Errors
/// Unreadable or unsupported inputs, or an unwritable output.
pub fn run(args: ImportSb3Args) -> anyhow::Result<()> {
    let device = DeviceKind::default().device();
    let ckpt = import_sb3(
        &args.model_zip,
        &args.vecnorm,
        args.name.as_deref(),
        &device,
    )
    .with_context(|| format!("importing {}", args.model_zip.display()))?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_import_dir(&ckpt.meta.agent_name, ckpt.meta.seed));
    ckpt.save(&out)?;
    println!(
        "imported {} (seed {}, {} steps) → {}",
        ckpt.meta.agent_name,
        ckpt.meta.seed.map_or("?".into(), |s| s.to_string()),
        ckpt.meta
            .num_timesteps
            .map_or("?".into(), |s| s.to_string()),
        out.display()
    );
    Ok(())
}
