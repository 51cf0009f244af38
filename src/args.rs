//! Options shared by several verbs: a run's (`run`, `sim`) and the ROS 2
//! node's (`run`, `replay`).

use std::path::PathBuf;

use clap::Args;

use bridges::ros::{self, RosConfig, Services};

/// Options shared by `run` and `sim`.
#[derive(Args, Clone, Debug)]
pub struct CommonArgs {
    /// Bundled profile name or path to a profile TOML.
    #[arg(long, default_value = motion_profiles::DEFAULT_PROFILE)]
    pub profile: String,
    /// How long to run, with its unit (5s, 1500ms, 2min, ...).
    #[arg(long, default_value = "5s", allow_hyphen_values = true)]
    pub duration: String,
    /// Fire a launch at this sim time (repeatable).
    #[arg(long = "fire-at", value_name = "TIME", allow_hyphen_values = true)]
    pub fire_at: Vec<String>,
    /// Fire the profile's program NAME starting at TIME, at its laying (repeatable).
    #[arg(
        long = "program-at",
        value_name = "NAME@TIME",
        allow_hyphen_values = true
    )]
    pub program_at: Vec<String>,
    /// Do not fly the rounds to impact (exits are still reported).
    #[arg(long)]
    pub no_flights: bool,
    /// Tick rate, Hz, overriding the profile's dt_ns (must divide 1 s into whole ns).
    #[arg(long, allow_hyphen_values = true, value_parser = positive_hz)]
    pub rate_hz: Option<u64>,
    /// Write every frame to this CSV file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Motion platform: bundled name, path to a platform TOML, or `auto`
    /// (the profile's station: hexapod-6dof, for ags17 hexapod-6dof-gunner).
    #[arg(long, default_value = motion_profiles::platform::AUTO_PLATFORM)]
    pub platform: String,
    /// Engage the platform at this sim time (it starts parked).
    #[arg(long = "engage-at", value_name = "TIME", allow_hyphen_values = true)]
    pub engage_at: Vec<String>,
    /// Park the platform at this sim time.
    #[arg(long = "park-at", value_name = "TIME", allow_hyphen_values = true)]
    pub park_at: Vec<String>,
    /// E-stop the platform at this sim time.
    #[arg(long = "estop-at", value_name = "TIME", allow_hyphen_values = true)]
    pub estop_at: Vec<String>,
    /// Set the vibro-isolation (ww4) at this sim time: MODE (passive,
    /// active, off-faulted), optionally with gains MODE:K_S1,K_S2 or
    /// MODE:K_S1F,K_S1R,K_S2F,K_S2R (repeatable).
    #[arg(
        long = "isolation-at",
        value_name = "MODE[:GAINS]@TIME",
        allow_hyphen_values = true
    )]
    pub isolation_at: Vec<String>,
}

/// `--rate-hz`: a whole positive number of Hz (a negative one is named as
/// such, not as an unknown option).
fn positive_hz(s: &str) -> Result<u64, String> {
    match s.trim().parse::<i128>() {
        Ok(v) if v > 0 && v <= u64::MAX as i128 => Ok(v as u64),
        Ok(v) => Err(format!("{v} Hz: the rate must be positive")),
        Err(_) => Err(format!("`{s}` is not a whole number of Hz")),
    }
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
            isolation_at: self.isolation_at.clone(),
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

/// The ROS 2 node's options.
#[derive(Args, Clone, Debug)]
pub struct RosArgs {
    /// ROS 2 node name.
    #[arg(long, default_value = "launchsim")]
    pub ros_node_name: String,
    /// ROS 2 namespace (`/` or `/a/b`).
    #[arg(long, default_value = "/")]
    pub ros_namespace: String,
    /// ROS 2 domain id (default: ROS_DOMAIN_ID, else 0).
    #[arg(long)]
    pub ros_domain_id: Option<u16>,
    /// Prefix of the ROS 2 frame ids (`vehicle`, `truck_body`, `launcher`).
    #[arg(long, default_value = "launchsim_")]
    pub frame_prefix: String,
}

impl RosArgs {
    /// The node these options ask for (domain from `ROS_DOMAIN_ID` unless
    /// given; loopback only as the environment says).
    pub fn config(&self, decimation: u32, services: Services) -> anyhow::Result<RosConfig> {
        let domain_id = match self.ros_domain_id {
            Some(d) => d,
            None => ros::domain_id_from_env()?,
        };
        Ok(RosConfig {
            node_name: self.ros_node_name.clone(),
            namespace: self.ros_namespace.clone(),
            domain_id,
            decimation,
            localhost_only: ros::localhost_only_from_env(),
            frame_prefix: self.frame_prefix.clone(),
            services,
            topics: None,
        })
    }
}

/// `--wait-subscribers N` and `--wait-timeout` of `launchsim run` (none for 0).
pub fn wait_subscribers(
    n: usize,
    timeout: &str,
    no_iceoryx: bool,
) -> anyhow::Result<Option<(usize, std::time::Duration)>> {
    if n == 0 {
        return Ok(None);
    }
    if no_iceoryx {
        anyhow::bail!("--wait-subscribers waits for iceoryx2 subscribers: not with --no-iceoryx");
    }
    let ns = rt_core::time::parse_duration_ns(timeout)
        .map_err(|e| anyhow::anyhow!("--wait-timeout: {e}"))?;
    Ok(Some((n, std::time::Duration::from_nanos(ns))))
}

/// The live Foxglove view.
#[derive(Args, Clone, Debug)]
pub struct FoxgloveArgs {
    /// Serve no live Foxglove view.
    #[arg(long)]
    pub no_foxglove: bool,
    /// Port of the Foxglove WebSocket server (0: any free one, printed).
    #[arg(long, default_value_t = 8765)]
    pub foxglove_port: u16,
    /// Address it binds (only this host by default).
    #[arg(long, default_value = "127.0.0.1")]
    pub foxglove_bind: String,
    /// Frames per second it sends (decimated from the loop's rate).
    #[arg(long, default_value_t = 100.0, allow_hyphen_values = true)]
    pub foxglove_rate: f64,
}

impl FoxgloveArgs {
    /// The view's options, checked against the loop's rate.
    pub fn options(&self, dt_ns: u64) -> anyhow::Result<Option<driver::view::ViewOptions>> {
        if self.no_foxglove {
            return Ok(None);
        }
        let loop_hz = 1e9 / dt_ns as f64;
        if !(self.foxglove_rate.is_finite()
            && self.foxglove_rate > 0.0
            && self.foxglove_rate <= loop_hz)
        {
            anyhow::bail!(
                "--foxglove-rate {}: must lie in (0, {loop_hz}] Hz (the loop's rate)",
                self.foxglove_rate
            );
        }
        if self.foxglove_bind.parse::<std::net::IpAddr>().is_err() {
            anyhow::bail!("--foxglove-bind {}: not an IP address", self.foxglove_bind);
        }
        Ok(Some(driver::view::ViewOptions {
            bind: self.foxglove_bind.clone(),
            port: self.foxglove_port,
            rate_hz: self.foxglove_rate,
        }))
    }
}
