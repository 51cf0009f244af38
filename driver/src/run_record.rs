//! What a paced run records about itself: where and how it records
//! ([`RecordOptions`]), the recording's metadata (everything needed to
//! re-run the session) and the topic names of its views.

use std::path::PathBuf;
use std::time::Duration;

use bridges::ros::RosConfig;
use recordings::recorder::{self, RecorderConfig};
use rt_core::pacing::OverrunPolicy;
use rt_core::rt_setup::RtConfig;

use crate::plan::Plan;

/// Where and how a paced run records.
#[derive(Clone, Debug)]
pub struct RecordOptions {
    /// Directory of the recordings.
    pub dir: PathBuf,
    /// The ROS 2 node name the topics are named after (also without ROS 2).
    pub node_name: String,
    /// Prefix of the frame ids.
    pub frame_prefix: String,
    /// A new file every this long of sim time (`None`: one file).
    pub split_every_ns: Option<u64>,
    /// The command that adds message indexes to each closed file, its path
    /// appended (the CLI: `launchsim index`; `recordings::index`).
    pub indexer: Option<Vec<std::ffi::OsString>>,
}

/// The run's settings the metadata names besides the plan.
pub(crate) struct RunFacts<'a> {
    /// What to do when ticks fall behind.
    pub overrun: OverrunPolicy,
    /// The loop thread's real-time setup, as requested.
    pub rt: &'a RtConfig,
    /// Publishing on iceoryx2.
    pub iceoryx: bool,
}

fn host_name() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is valid for its length; gethostname NUL-terminates
    // on success (truncation is cut at the first NUL below).
    let rc = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) };
    if rc != 0 {
        return "unknown".into();
    }
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    String::from_utf8_lossy(&buf[..end]).into_owned()
}

/// Everything needed to re-run the session, as the recording's metadata.
pub(crate) fn record_config(
    a: &RunFacts,
    r: &RecordOptions,
    plan: &Plan,
    ros: Option<&RosConfig>,
) -> RecorderConfig {
    let now_s = rt_core::pacing::realtime_ns().div_euclid(1_000_000_000);
    let dir = r.dir.clone();
    let name = plan
        .profile
        .source
        .trim_start_matches("<bundled ")
        .trim_end_matches('>')
        .rsplit('/')
        .next()
        .unwrap_or("profile")
        .trim_end_matches(".toml")
        .to_string();
    let (namespace, _) = topic_names(ros, Some(r));
    let mut m = std::collections::BTreeMap::new();
    m.insert("launchsim version".into(), env!("CARGO_PKG_VERSION").into());
    m.insert("profile".into(), plan.profile.source.clone());
    m.insert("profile model".into(), plan.profile.model_name().into());
    m.insert(
        "profile fnv1a64".into(),
        recorder::fnv1a64(plan.profile.text.as_bytes()),
    );
    m.insert("dt_ns".into(), plan.dt_ns.to_string());
    m.insert("rate_hz".into(), format!("{}", 1e9 / plan.dt_ns as f64));
    m.insert("ticks".into(), plan.ticks.to_string());
    m.insert(
        "command-line commands".into(),
        plan.commands
            .iter()
            .map(|(t, k)| format!("{k}@{t}"))
            .collect::<Vec<_>>()
            .join(","),
    );
    m.insert("platform".into(), plan.platform.source.clone());
    m.insert(
        "flights".into(),
        if plan.flights { "on" } else { "off" }.into(),
    );
    m.insert(
        "platform fnv1a64".into(),
        recorder::fnv1a64(plan.platform.text.as_bytes()),
    );
    m.insert(
        "overrun policy".into(),
        match a.overrun {
            OverrunPolicy::CatchUp { max_late } => format!("catch-up, max {max_late} late"),
            OverrunPolicy::Skip => "skip".into(),
        },
    );
    m.insert("real-time requested".into(), format!("{:?}", a.rt));
    m.insert("host".into(), host_name());
    m.insert("start (unix s)".into(), now_s.to_string());
    m.insert("iceoryx2".into(), a.iceoryx.to_string());
    m.insert(
        "ROS 2".into(),
        ros.map_or("off".into(), |r| {
            format!(
                "{namespace} domain {} decimation {}",
                r.domain_id, r.decimation
            )
        }),
    );
    RecorderConfig {
        path: recorder::file_name(&dir, now_s, &name),
        namespace,
        frame_prefix: r.frame_prefix.clone(),
        metadata: m,
        profile_text: plan.profile.text.clone(),
        platform_text: Some(plan.platform.text.clone()),
        // 80 ms: with the recorder's 5 ms polling, the last flushed chunk is never
        // more than 100 ms old (issue 4: a crash loses at most 100 ms).
        flush_every: Duration::from_millis(80),
        split_every_ticks: r.split_every_ns.map(|ns| (ns / plan.dt_ns).max(1)),
        indexer: r.indexer.clone(),
    }
}

/// The topic namespace and frame-id prefix of a run's views: the ROS 2
/// node's, else the recording's, else launchsim's defaults.
pub(crate) fn topic_names(
    ros: Option<&RosConfig>,
    record: Option<&RecordOptions>,
) -> (String, String) {
    match (ros, record) {
        (Some(r), _) if r.namespace != "/" => (
            format!("{}/{}", r.namespace.trim_end_matches('/'), r.node_name),
            r.frame_prefix.clone(),
        ),
        (Some(r), _) => (format!("/{}", r.node_name), r.frame_prefix.clone()),
        (None, Some(r)) => (format!("/{}", r.node_name), r.frame_prefix.clone()),
        (None, None) => ("/launchsim".into(), "launchsim_".into()),
    }
}
