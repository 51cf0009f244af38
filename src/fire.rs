//! `launchsim fire`: a launch or a program on the running driver.

use std::path::Path;

use anyhow::{Context, Result, bail};
use clap::Args;

use bridges::client::sender_id;
use bridges::wire::{CommandRecord, MAX_PROGRAM_SHOTS, command_flags, command_kind, timing};
use rt_core::time::parse_duration_ns;

use crate::client::{ClientArgs, send_and_wait};

/// `launchsim fire`.
#[derive(Args, Clone, Debug)]
pub struct FireArgs {
    /// Sim time of the launch (default: now).
    #[arg(
        long,
        value_name = "TIME",
        conflicts_with = "after",
        allow_hyphen_values = true
    )]
    pub at: Option<String>,
    /// Delay after the driver receives the command.
    #[arg(long, value_name = "DELAY", allow_hyphen_values = true)]
    pub after: Option<String>,
    /// A program: a name from the running profile, or a program TOML file.
    #[arg(long, value_name = "NAME|FILE")]
    pub program: Option<String>,
    /// Launcher elevation the trainee fires at, degrees (checked against the model's).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub elevation: Option<f64>,
    #[command(flatten)]
    pub client: ClientArgs,
}

fn signed_ns(s: &str, what: &str) -> Result<i64> {
    let ns = parse_duration_ns(s).with_context(|| format!("{what} {s}"))?;
    i64::try_from(ns).with_context(|| format!("{what} {s}: too large"))
}

/// Builds the command record of `launchsim fire`.
pub fn fire_record(a: &FireArgs, sender: u64) -> Result<CommandRecord> {
    let (t, time_ns) = match (&a.at, &a.after) {
        (Some(at), _) => (timing::AT, signed_ns(at, "--at")?),
        (None, Some(after)) => (timing::AFTER, signed_ns(after, "--after")?),
        (None, None) => (timing::NOW, 0),
    };
    let mut r = CommandRecord::new(command_kind::FIRE, sender, 1, t, time_ns);
    if let Some(p) = &a.program {
        r.kind = command_kind::PROGRAM;
        if Path::new(p).is_file() {
            let prog = motion_profiles::program::load(p)?;
            if prog.offsets_ns.len() > MAX_PROGRAM_SHOTS {
                bail!("--program {p}: more than {MAX_PROGRAM_SHOTS} shots");
            }
            r.shot_count = prog.offsets_ns.len() as u32;
            for (dst, &o) in r.shot_offsets_ns.iter_mut().zip(&prog.offsets_ns) {
                *dst = o as i64;
            }
        } else {
            motion_profiles::program::check_name(p).map_err(|why| {
                anyhow::anyhow!("--program {p}: not a file, and as a name it {why}")
            })?;
            r.set_program_name(p);
        }
    }
    if let Some(deg) = a.elevation {
        r.flags |= command_flags::HAS_ELEVATION;
        r.elevation_rad = deg.to_radians();
    }
    Ok(r)
}

/// `launchsim fire`.
pub fn run(a: FireArgs) -> Result<()> {
    let rec = fire_record(&a, sender_id())?;
    send_and_wait(&rec, &a.client.timeout)
}
