//! `launchsim cueing-report`: one offline launch through the cueing stage
//! (studies::cueing_report), summary on stdout, text and figure in DIR.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

/// `launchsim cueing-report`.
#[derive(Args, Clone, Debug)]
pub struct ReportArgs {
    /// Bundled profile name or path to a profile TOML.
    #[arg(long, default_value = motion_profiles::DEFAULT_PROFILE)]
    pub profile: String,
    /// Motion platform: bundled name or path to a platform TOML.
    #[arg(long, default_value = motion_profiles::platform::AUTO_PLATFORM)]
    pub platform: String,
    /// Directory for cueing-report.txt and cueing-report.{png,svg} (created).
    #[arg(long, default_value = ".")]
    pub out: PathBuf,
    /// Launch time (default: 1 s after the engage ramp and the cues' fade-in have ended).
    #[arg(long, allow_hyphen_values = true)]
    pub fire_at: Option<String>,
    /// Run length (default: 8 s after the launch, for the washout to return).
    #[arg(long, allow_hyphen_values = true)]
    pub duration: Option<String>,
}

pub fn run(a: ReportArgs) -> Result<()> {
    let r = studies::cueing_report::run(&studies::cueing_report::ReportRequest {
        profile: a.profile,
        platform: a.platform,
        out: a.out,
        fire_at: a.fire_at,
        duration: a.duration,
    })?;
    print!("{}", r.text);
    out!(
        "wrote {}, {} and {}",
        r.txt.display(),
        r.figure.png.display(),
        r.figure.svg.display()
    );
    Ok(())
}
