//! `launchsim replay FILE`: republish a recording on iceoryx2 and ROS 2,
//! paced as recorded (driver::replay holds the how).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use bridges::ros::Services;
use driver::replay::ReplayOptions;

use crate::args::RosArgs;

/// `launchsim replay`.
#[derive(Args, Clone, Debug)]
pub struct ReplayArgs {
    /// The recording.
    pub file: PathBuf,
    /// Speed: 1 = as recorded, 0.5 = half speed (0.01 to 100).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub rate: f64,
    /// Start over at the end until Ctrl-C.
    #[arg(long = "loop")]
    pub repeat: bool,
    /// Hold before the first frame until `launchsim resume` (or `step`).
    #[arg(long)]
    pub paused: bool,
    /// First sim time to replay.
    #[arg(long, value_name = "TIME", allow_hyphen_values = true)]
    pub start: Option<String>,
    /// Last sim time to replay.
    #[arg(long, value_name = "TIME", allow_hyphen_values = true)]
    pub end: Option<String>,
    /// Do not publish on ROS 2.
    #[arg(long)]
    pub no_ros: bool,
    /// Do not publish on iceoryx2.
    #[arg(long)]
    pub no_iceoryx: bool,
    #[command(flatten)]
    pub ros: RosArgs,
    #[command(flatten)]
    pub foxglove: crate::args::FoxgloveArgs,
    /// Republish only these topics (recorded names, comma-separated or
    /// repeated: /launchsim/truck/imu,/launchsim/motion_frame); default: all.
    #[arg(long, value_delimiter = ',', value_name = "TOPIC")]
    pub topics: Option<Vec<String>>,
}

pub fn run(a: ReplayArgs) -> Result<()> {
    let rec = recordings::reader::read_file(&a.file)?;
    let ros = if a.no_ros {
        None
    } else {
        Some(a.ros.config(1, Services::Replay)?)
    };
    let options = ReplayOptions {
        rate: a.rate,
        repeat: a.repeat,
        paused: a.paused,
        start: a.start,
        end: a.end,
        iceoryx: !a.no_iceoryx,
        ros,
        topics: a.topics,
        foxglove: a.foxglove.options(dt_of(&rec))?,
    };
    let bar = crate::progress::time_bar("replay");
    let line = driver::replay::replay(
        &a.file.display().to_string(),
        &rec,
        options,
        &crate::progress::callback(&bar),
    );
    bar.finish_and_clear();
    out!("{}", line?);
    Ok(())
}

/// The recording's tick (its `dt_ns` metadata; 1 ms if it has none, which
/// the replay itself then refuses with the reason).
fn dt_of(rec: &recordings::reader::Recording) -> u64 {
    rec.metadata
        .get("launchsim")
        .and_then(|m| m.get("dt_ns"))
        .and_then(|d| d.parse().ok())
        .unwrap_or(1_000_000)
}
