//! `launchsim set-isolation`: the vibro-isolation's mode (and gains) on the
//! running driver (the WW-4's mounts), acknowledged like `fire`.

use anyhow::{Context, Result};
use clap::Args;

use bridges::client::sender_id;
use bridges::wire::{CommandRecord, timing};
use rt_core::time::parse_duration_ns;

use crate::client::{ClientArgs, send_and_wait};

/// `launchsim set-isolation`.
#[derive(Args, Clone, Debug)]
pub struct IsolationArgs {
    /// passive, active or off-faulted (the servos stuck where they are).
    pub mode: String,
    /// New gains: K_S1,K_S2 for both devices, or K_S1F,K_S1R,K_S2F,K_S2R
    /// (checked by the driver: a gain that makes the loop unstable is
    /// refused with the reason).
    #[arg(long, value_name = "GAINS", allow_hyphen_values = true)]
    pub gains: Option<String>,
    /// Sim time to apply it at (default: the next tick).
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
    #[command(flatten)]
    pub client: ClientArgs,
}

/// The command record of `launchsim set-isolation`.
pub fn record(a: &IsolationArgs, sender: u64) -> Result<CommandRecord> {
    let spec = match &a.gains {
        Some(g) => format!("{}:{g}", a.mode),
        None => a.mode.clone(),
    };
    let setting = driver::plan::parse_isolation(&spec)?;
    let ns = |s: &str, what: &str| -> Result<i64> {
        let v = parse_duration_ns(s).with_context(|| format!("{what} {s}"))?;
        i64::try_from(v).with_context(|| format!("{what} {s}: too large"))
    };
    let (t, time_ns) = match (&a.at, &a.after) {
        (Some(at), _) => (timing::AT, ns(at, "--at")?),
        (None, Some(after)) => (timing::AFTER, ns(after, "--after")?),
        (None, None) => (timing::NOW, 0),
    };
    Ok(CommandRecord::set_isolation(sender, 1, t, time_ns, setting))
}

/// `launchsim set-isolation`.
pub fn run(a: IsolationArgs) -> Result<()> {
    let rec = record(&a, sender_id())?;
    send_and_wait(&rec, &a.client.timeout)
}
