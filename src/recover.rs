//! `launchsim recover FILE`: rewrite a recording without footer (a crashed
//! run) as a valid, indexed file.

use std::path::PathBuf;

use anyhow::{Result, anyhow, bail};
use clap::Args;

/// `launchsim recover`.
#[derive(Args, Clone, Debug)]
pub struct RecoverArgs {
    /// The damaged recording.
    pub file: PathBuf,
    /// Where to write the recovered file (default: FILE with `.recovered.mcap`).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
}

pub fn run(a: RecoverArgs) -> Result<()> {
    let out = a.output.clone().unwrap_or_else(|| {
        let mut p = a.file.clone().into_os_string();
        p.push(".recovered.mcap");
        PathBuf::from(p)
    });
    if out == a.file {
        bail!("--output must differ from the input");
    }
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_message("recover: copying messages");
    let mut n = 0u64;
    let copied = recordings::reader::copy(&a.file, &out, |_, _| {
        n += 1;
        if n % 10_000 == 0 {
            spinner.set_message(format!("recover: {n} messages copied"));
            spinner.tick();
        }
    });
    spinner.finish_and_clear();
    let (n, damage) = copied.map_err(|e| anyhow!("{}: {e}", a.file.display()))?;
    out!(
        "recover: {n} messages written to {}{}",
        out.display(),
        damage.map_or(String::new(), |d| format!(
            " (the input ends in a damaged record: {d})"
        ))
    );
    Ok(())
}
