//! `launchsim run`: the paced driver with its bridges and recorder.

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, ValueEnum};

use bridges::ros::{RosConfig, Services};
use driver::RtArgs;
use driver::paced::{PacedOptions, RecordOptions};
use rt_core::pacing::OverrunPolicy;

use crate::args::{CommonArgs, FoxgloveArgs, RosArgs, print_report};

/// What to do when ticks fall behind.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Overrun {
    /// Run missed ticks back to back (at most --max-late in a row), then skip.
    CatchUp,
    /// Drop missed ticks; sim time stays locked to wall time.
    Skip,
}

/// `launchsim run`.
#[derive(Args, Clone, Debug)]
pub struct PacedArgs {
    #[command(flatten)]
    pub common: CommonArgs,
    /// Overrun policy.
    #[arg(long, value_enum, default_value_t = Overrun::CatchUp)]
    pub overrun: Overrun,
    /// Late ticks run back to back before catch-up gives up and skips.
    #[arg(long, default_value_t = 10)]
    pub max_late: u32,
    #[command(flatten)]
    pub rt: RtArgs,
    #[command(flatten)]
    pub bridges: BridgeArgs,
}

/// Transports of `launchsim run`.
#[derive(Args, Clone, Debug)]
pub struct BridgeArgs {
    /// Do not record the run to MCAP.
    #[arg(long)]
    pub no_record: bool,
    /// Directory of the recordings (default: $XDG_DATA_HOME/launchsim/recordings).
    #[arg(long, value_name = "DIR")]
    pub record_dir: Option<PathBuf>,
    /// Do not publish on ROS 2 (no DDS participant is created).
    #[arg(long)]
    pub no_ros: bool,
    /// Do not publish on iceoryx2 nor take commands from it.
    #[arg(long)]
    pub no_iceoryx: bool,
    /// Start the loop only once this many iceoryx2 subscribers are connected
    /// to the motion frames (so they see tick 0); exit 1 after `--wait-timeout`.
    #[arg(long, default_value_t = 0, value_name = "N")]
    pub wait_subscribers: usize,
    /// How long `--wait-subscribers` waits.
    #[arg(
        long,
        default_value = "60s",
        value_name = "DURATION",
        allow_hyphen_values = true
    )]
    pub wait_timeout: String,
    /// With outputs to platform controllers and an `--engage-at`, wait this
    /// long at most for every controller to be ready before the loop starts
    /// (exit 1 if one is not); `0s`: start at once (the engage is then
    /// refused while a controller is not ready).
    #[arg(
        long,
        default_value = "30s",
        value_name = "DURATION",
        allow_hyphen_values = true
    )]
    pub wait_outputs: String,
    /// Start a new recording file every this long (`0`: one file). Bounds
    /// the recorder's memory in an all-day run: the MCAP writer holds every
    /// chunk's index until it closes the file (2 min: 1500 chunks, an index
    /// vector of 2048 entries, ~260 KiB; 5 min doubled it to 4096).
    #[arg(
        long,
        default_value = "2min",
        value_name = "DURATION",
        allow_hyphen_values = true
    )]
    pub split_every: String,
    /// Take no command over ROS 2 (no services, no ~/command topic): only
    /// the local console (iceoryx2) may fire and move the platform.
    #[arg(long)]
    pub no_ros_commands: bool,
    #[command(flatten)]
    pub ros: RosArgs,
    /// Publish every n-th tick on the per-tick ROS 2 topics.
    #[arg(long, default_value_t = 1)]
    pub ros_decimation: u32,
    #[command(flatten)]
    pub foxglove: FoxgloveArgs,
    /// Drive a platform controller (repeatable): `moog:HOST:PORT`,
    /// `motion4sim-position:udp:HOST:PORT`, `motion4sim-direct:serial:PATH@BAUD`,
    /// `template:TO,bits=10,frame=…`; keys after commas as in the platform
    /// profile's [output.NAME] tables (README, "Outputs").
    #[arg(long = "output", value_name = "KIND:TO[,KEY=VALUE…]", value_parser = parse_output)]
    pub outputs: Vec<motion_profiles::output::OutputDecl>,
}

fn parse_output(s: &str) -> std::result::Result<motion_profiles::output::OutputDecl, String> {
    motion_profiles::output::OutputDecl::from_cli(s).map_err(|e| e.message)
}

impl BridgeArgs {
    fn ros_config(&self) -> Result<Option<RosConfig>> {
        if self.no_ros {
            return Ok(None);
        }
        Ok(Some(self.ros.config(
            self.ros_decimation,
            if self.no_ros_commands {
                Services::NoCommands
            } else {
                Services::Driver
            },
        )?))
    }
}

pub fn run(a: PacedArgs) -> Result<()> {
    let plan = driver::plan(&a.common.request())?;
    let split_every = rt_core::time::parse_duration_ns(&a.bridges.split_every)
        .map_err(|e| anyhow::anyhow!("--split-every: {e}"))?;
    let b = &a.bridges;
    let wait = crate::args::wait_subscribers(b.wait_subscribers, &b.wait_timeout, b.no_iceoryx)?;
    let options = PacedOptions {
        overrun: match a.overrun {
            Overrun::CatchUp => OverrunPolicy::CatchUp {
                max_late: a.max_late,
            },
            Overrun::Skip => OverrunPolicy::Skip,
        },
        rt: a.rt.config(plan.dt_ns)?,
        iceoryx: !a.bridges.no_iceoryx,
        ros: a.bridges.ros_config()?,
        record: (!a.bridges.no_record).then(|| RecordOptions {
            dir: a
                .bridges
                .record_dir
                .clone()
                .unwrap_or_else(recordings::recorder::default_dir),
            node_name: a.bridges.ros.ros_node_name.clone(),
            frame_prefix: a.bridges.ros.frame_prefix.clone(),
            split_every_ns: Some(split_every).filter(|&ns| ns > 0),
            indexer: std::env::current_exe()
                .ok()
                .map(|exe| vec![exe.into_os_string(), "index".into()]),
        }),
        csv: a.common.csv.clone(),
        foxglove: a.bridges.foxglove.options(plan.dt_ns)?,
        outputs: a.bridges.outputs.clone(),
        wait_subscribers: wait,
        wait_outputs: std::time::Duration::from_nanos(
            rt_core::time::parse_duration_ns(&a.bridges.wait_outputs)
                .map_err(|e| anyhow::anyhow!("--wait-outputs: {e}"))?,
        ),
    };
    print_report(driver::paced::paced(
        &plan,
        options,
        &|l| out!("{l}"),
        &|w| eprintln!("launchsim: {w}"),
    )?)
}
