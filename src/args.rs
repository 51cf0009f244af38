//! Options shared by `run` and `sim`.

use std::path::PathBuf;

use clap::Args;

/// Options shared by `run` and `sim`.
#[derive(Args, Clone, Debug)]
pub struct CommonArgs {
    /// Bundled profile name or path to a profile TOML.
    #[arg(long, default_value = motion_profiles::DEFAULT_PROFILE)]
    pub profile: String,
    /// How long to run (5s, 1500ms, ...).
    #[arg(long, default_value = "5s")]
    pub duration: String,
    /// Fire a launch at this sim time (repeatable).
    #[arg(long = "fire-at", value_name = "TIME")]
    pub fire_at: Vec<String>,
    /// Fire the profile's program NAME starting at TIME, at its laying (repeatable).
    #[arg(long = "program-at", value_name = "NAME@TIME")]
    pub program_at: Vec<String>,
    /// Do not fly the rounds to impact (exits are still reported).
    #[arg(long)]
    pub no_flights: bool,
    /// Tick rate, overriding the profile's dt_ns (must divide 1 s into whole ns).
    #[arg(long)]
    pub rate_hz: Option<u64>,
    /// Write every frame to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Motion platform: bundled name or path to a platform TOML.
    #[arg(long, default_value = motion_profiles::DEFAULT_PLATFORM)]
    pub platform: String,
    /// Engage the platform at this sim time (it starts parked).
    #[arg(long = "engage-at", value_name = "TIME")]
    pub engage_at: Vec<String>,
    /// Park the platform at this sim time.
    #[arg(long = "park-at", value_name = "TIME")]
    pub park_at: Vec<String>,
    /// E-stop the platform at this sim time.
    #[arg(long = "estop-at", value_name = "TIME")]
    pub estop_at: Vec<String>,
}

impl CommonArgs {
    /// The run these options ask for.
    pub fn request(&self) -> driver::RunRequest {
        driver::RunRequest {
            profile: self.profile.clone(),
            duration: self.duration.clone(),
            fire_at: self.fire_at.clone(),
            program_at: self.program_at.clone(),
            no_flights: self.no_flights,
            rate_hz: self.rate_hz,
            platform: self.platform.clone(),
            engage_at: self.engage_at.clone(),
            park_at: self.park_at.clone(),
            estop_at: self.estop_at.clone(),
        }
    }
}

/// Prints a report and hands back the error met after it, if any.
pub fn print_report((text, error): (String, Option<driver::Error>)) -> anyhow::Result<()> {
    print!("{text}");
    match error {
        Some(e) => Err(e.into()),
        None => Ok(()),
    }
}
