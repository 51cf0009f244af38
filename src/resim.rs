//! `launchsim resim FILE`: re-simulate a recording, compare bit for bit.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use crate::client::ClientError;

/// `launchsim resim`.
#[derive(Args, Clone, Debug)]
pub struct ResimArgs {
    /// The recording.
    pub file: PathBuf,
}

pub fn run(a: ResimArgs) -> Result<()> {
    let rec = driver::resim::with_earlier_parts(&a.file, recordings::reader::read_file(&a.file)?)?;
    let rec = driver::resim::with_later_impacts(&a.file, rec)?;
    let bar = crate::progress::bar("resim", "ticks");
    let r = driver::resim::resim(
        &a.file.display().to_string(),
        &rec,
        &crate::progress::callback(&bar),
    );
    bar.finish_and_clear();
    match r {
        Ok(line) => {
            out!("{line}");
            Ok(())
        }
        Err(driver::Error::Differs(message)) => Err(ClientError { message, code: 1 }.into()),
        Err(e) => Err(e.into()),
    }
}
