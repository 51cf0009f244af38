//! The MCAP recorder: a non-real-time thread that writes every frame, the
//! ROS 2 messages launchsim publishes for it, the event log and the
//! diagnostics of a paced run into one MCAP file, from bounded lock-free
//! handoffs that never block the loop.
//!
//! File layout (rosbag2 style, so Foxglove and rosbag2 read it):
//! - header profile `ros2`; zstd chunks, closed at least every
//!   [`RecorderConfig::flush_every`] (100 ms) so that a crash loses at most
//!   that much;
//! - channels, message encoding `cdr`, schemas `ros2msg` with their
//!   dependencies: `<ns>/truck/imu`, `<ns>/launcher/imu` (`sensor_msgs/msg/Imu`),
//!   `<ns>/{truck,launcher}/accel` (`AccelStamped`), `<ns>/{truck,launcher}/twist`
//!   (`TwistStamped`), `<ns>/platform/pose_setpoint` (`PoseStamped`),
//!   `<ns>/platform/{twist,accel}_setpoint`, `<ns>/platform/actuator_commands`
//!   (`std_msgs/msg/Float64MultiArray`), `<ns>/events` (`launchsim_msgs/msg/LaunchEvent`: every
//!   command with the tick it took effect at, rejections, drops, faults),
//!   `/diagnostics` (`DiagnosticArray`, 1 Hz); the bytes are those the ROS 2
//!   bridge sends (`bridges::ros::schema::encode`, the serializer RustDDS uses);
//! - `<ns>/motion_frame`: every `MotionFrame`, for replay and bit-exact
//!   re-simulation, as a CDR `launchsim_msgs/msg/MotionFrame`
//!   (`ros2/launchsim_msgs`): the encapsulation header and the frame's 624
//!   bytes (`bridges::ros::schema::motion_frame_cdr`); before that schema it
//!   was schemaless (`reader::MOTION_FRAME_ENCODING`), which the reader still takes;
//! - every channel with `offered_qos_profiles` (the QoS its ROS 2 publisher
//!   offers, as rosbag2 writes it), and a `rosbag2` metadata record with
//!   `ROS_DISTRO`;
//! - metadata `launchsim` (version, profile, its FNV-1a hash, tick, overrun
//!   policy, host, start time) written first, `launchsim.end` (real-time
//!   settings granted, counts, overflows) at the end; the profile TOML as the
//!   attachments `profile.toml` and `platform.toml`.
//!
//! Log and publish times are the frame's system-clock stamp (events: the time
//! the driver published them).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use bridges::diag::{Diagnostics, RecorderHealth};
use bridges::ros::msgs::Time;
use bridges::ros::schema::{
    DIAGNOSTICS_DEPTH, EVENTS_DEPTH, MOTION_FRAME_CDR_LEN, MOTION_FRAME_SCHEMA, SENSOR_DEPTH,
    definitions, encode, motion_frame_cdr, offered_qos_profiles,
};
use bridges::ros::{
    RosStats, accel_of, actuator_command_of, imu_of, launch_event_of, platform_accel_of,
    platform_pose_of, platform_twist_of, twist_of,
};
use bridges::wire::EventRecord;

use crate::index::Indexer;
use rt_core::command::Handoff;
use rt_core::frame::MotionFrame;

/// Settings of one recording.
#[derive(Clone, Debug)]
pub struct RecorderConfig {
    /// The file to create.
    pub path: PathBuf,
    /// Topic namespace: the ROS node's full name, e.g. `/launchsim`.
    pub namespace: String,
    /// Frame id prefix (as the ROS bridge's).
    pub frame_prefix: String,
    /// Metadata `launchsim` (name → value).
    pub metadata: BTreeMap<String, String>,
    /// The profile's TOML text, attached.
    pub profile_text: String,
    /// The platform profile's TOML text, attached as `platform.toml` (none:
    /// the run had no platform).
    pub platform_text: Option<String>,
    /// How often the open chunk is closed and written.
    pub flush_every: Duration,
    /// Start a new file (part) every this many ticks (`None`: one file).
    /// Why: the MCAP writer keeps each chunk's index in memory until it
    /// writes the file's summary, ~1.7 KB/s at a chunk per 80 ms, so one
    /// all-day file would grow the recorder without bound; parts bound it.
    pub split_every_ticks: Option<u64>,
    /// The command that adds message indexes to each closed part, its path
    /// appended (`launchsim index`; see [`crate::index`]); `None`: parts keep
    /// chunk indexes only.
    pub indexer: Option<Vec<std::ffi::OsString>>,
}

/// Part `k` (1-based) of the recording whose first part is `first`:
/// `first` itself, then `<stem>.part002.mcap`, `<stem>.part003.mcap`, …
pub fn part_path(first: &Path, k: u32) -> PathBuf {
    if k <= 1 {
        return first.to_path_buf();
    }
    let stem = first
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    first.with_file_name(format!("{stem}.part{k:03}.mcap"))
}

/// A recording could not be made.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// File system.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// OS error.
        source: std::io::Error,
    },
    /// The MCAP writer.
    #[error("{path}: writing MCAP: {message}")]
    Mcap {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
}

/// What the recorder wrote.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RecordReport {
    /// The file.
    pub path: PathBuf,
    /// Messages written, all channels.
    pub messages: u64,
    /// Frames written.
    pub frames: u64,
    /// Bytes of the finished file.
    pub bytes: u64,
    /// Frames the recorder's handoff could not take (the recording says so).
    pub frames_lost: u64,
    /// Write errors after the start (the recording is then incomplete).
    pub write_errors: u64,
    /// The first write error.
    pub first_error: Option<String>,
    /// Why the recording stopped before the run's end (the disk filling):
    /// the file is complete and indexed up to there.
    pub stopped: Option<String>,
    /// Frames that came after that stop and were not recorded.
    pub frames_not_recorded: u64,
    /// Files the recording was split into (1: not split; see [`part_path`]).
    pub parts: u32,
    /// CPU time the recorder thread used (user + system), ns.
    pub cpu_ns: u64,
    /// Parts the indexer rewrote with message indexes.
    pub indexed: u32,
    /// Parts it could not (each left as recorded), with why.
    pub index_failures: Vec<String>,
    /// Parts closed after [`SPLIT_WAIT`] without word that the events of
    /// their last ticks had come (a control thread stalled that long); such
    /// a part may lack an event of its last ticks.
    pub early_splits: u32,
}

/// CPU time of the calling thread (user + system), ns.
fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: valid clock id and out-pointer.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Inputs of the recorder thread.
pub struct RecorderPorts {
    /// Frames (its own handoff from the loop).
    pub frames: Arc<Handoff<MotionFrame>>,
    /// Events (from the control thread).
    pub events: Arc<Handoff<EventRecord>>,
    /// Diagnostics snapshots (from the control thread).
    pub diagnostics: Arc<Handoff<Diagnostics>>,
    /// Where the recorder reports its own trouble (read by the control
    /// thread for `/diagnostics`).
    pub health: Arc<RecorderHealth>,
    /// Every event of a tick below this is in `events` (the control
    /// thread's pass over the loop's events). With it, a part is closed
    /// only once the events of its last ticks are in it, so that every
    /// part re-simulates (a command applied in a part's last ticks used to
    /// reach the recorder after the split, issue 29). `None`: split at
    /// once (no control thread, as in benchmarks).
    pub events_through: Option<Arc<AtomicU64>>,
}

/// How long a split waits for the events of the part it closes before it
/// splits anyway (counted in [`RecordReport::early_splits`]): the control
/// thread passes over the loop's events at least every 10 ms, and the frame
/// handoff holds 16 s, so no frame is lost by the wait.
pub const SPLIT_WAIT: Duration = Duration::from_secs(1);

/// Free space below which the recording stops, closing its file complete
/// (summary and footer written) rather than failing mid-chunk: 1 MiB, plus
/// 128 bytes per chunk for the summary's chunk index. Checked at every
/// flush (100 ms, about 50 kB of data at 1 kHz), so only another process
/// filling the disk faster than that can still make a write fail; the file
/// then lacks its summary and `launchsim recover` rebuilds it.
pub const LOW_WATER_BYTES: u64 = 1 << 20;

/// A running recorder.
pub struct Recorder {
    stop: Arc<AtomicBool>,
    end_metadata: Arc<std::sync::Mutex<BTreeMap<String, String>>>,
    handle: JoinHandle<RecordReport>,
}

impl Recorder {
    /// Writes what is left, the end metadata (plus `extra`) and the summary;
    /// returns the report.
    pub fn finish(self, extra: BTreeMap<String, String>) -> std::thread::Result<RecordReport> {
        if let Ok(mut m) = self.end_metadata.lock() {
            m.extend(extra);
        }
        self.stop.store(true, Ordering::Release);
        self.handle.join()
    }
}

/// 64-bit FNV-1a of `bytes`, as 16 hex digits (the profile's content hash).
pub fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// `YYYYMMDDTHHMMSSZ` of a Unix time in seconds (UTC).
pub fn utc_stamp(unix_s: i64) -> String {
    let days = unix_s.div_euclid(86_400);
    let secs = unix_s.rem_euclid(86_400);
    // Civil from days (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + if m <= 2 { 1 } else { 0 };
    format!(
        "{y:04}{m:02}{d:02}T{:02}{:02}{:02}Z",
        secs / 3600,
        secs % 3600 / 60,
        secs % 60
    )
}

/// The default directory: `$XDG_DATA_HOME/launchsim/recordings`, else
/// `~/.local/share/launchsim/recordings`.
pub fn default_dir() -> PathBuf {
    match std::env::var_os("XDG_DATA_HOME").filter(|v| !v.is_empty()) {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(std::env::var_os("HOME").unwrap_or_else(|| ".".into()))
            .join(".local/share"),
    }
    .join("launchsim/recordings")
}

/// `<dir>/<UTC start>-<profile>.mcap`.
pub fn file_name(dir: &Path, unix_s: i64, profile: &str) -> PathBuf {
    let safe: String = profile
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    dir.join(format!("{}-{safe}.mcap", utc_stamp(unix_s)))
}

struct Channels {
    frame: u16,
    imu: [u16; 2],
    accel: [u16; 2],
    twist: [u16; 2],
    /// pose, twist, accel setpoints and actuator commands.
    platform: [u16; 4],
    events: u16,
    diagnostics: u16,
}

struct State {
    writer: mcap::Writer<BufWriter<File>>,
    ch: Channels,
    seq: u32,
    report: RecordReport,
    frame_prefix: String,
    dir: PathBuf,
    chunks: u64,
    part_frames: u64,
    health: Arc<RecorderHealth>,
}

/// Bytes free for an unprivileged writer on the file system of `dir`.
fn free_bytes(dir: &Path) -> Option<u64> {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
    // SAFETY: a valid NUL-terminated path and an out-pointer to plain data.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    if unsafe { libc::statvfs(c.as_ptr(), &mut st) } != 0 {
        return None;
    }
    Some(st.f_bavail as u64 * st.f_frsize as u64)
}

fn mcap_err(path: &Path) -> impl Fn(mcap::McapError) -> RecordError + '_ {
    move |e| RecordError::Mcap {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

impl State {
    fn open(cfg: &RecorderConfig, health: Arc<RecorderHealth>) -> Result<Self, RecordError> {
        let io = |source| RecordError::Io {
            path: cfg.path.display().to_string(),
            source,
        };
        if let Some(dir) = cfg.path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = File::create(&cfg.path).map_err(io)?;
        let me = mcap_err(&cfg.path);
        let mut writer = mcap::WriteOptions::new()
            .profile("ros2")
            .library(format!("launchsim {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            // One thread: mcap's default (a zstd worker per CPU) kept ~60 MiB
            // more resident, locked under mlockall (`scripts/soak 10min`: 172
            // against 110 MiB after 30 s), for a stream one thread compresses
            // with a fraction of a CPU (every run's summary: `recorder CPU`;
            // NOTES.md, issue 16).
            .compression_threads(0)
            // Chunks close on the flush timer, not on size (unless huge).
            .chunk_size(Some(64 << 20))
            // No per-chunk message indexes while recording: the mcap writer
            // keeps every chunk's index in memory until the summary is
            // written, and with message indexes (13 channels) that grew ~6 KB/s
            // at a chunk per 80 ms, without them ~1.7 KB/s (scripts/soak;
            // NOTES.md, issue 16). Each closed part gets them from the indexer
            // (`crate::index`), for the readers that select chunks by them.
            .emit_message_indexes(false)
            .create(BufWriter::new(file))
            .map_err(&me)?;
        let mut schema = BTreeMap::new();
        for (name, text) in definitions() {
            let id = writer
                .add_schema(name, "ros2msg", text.as_bytes())
                .map_err(&me)?;
            schema.insert(name, id);
        }
        // Each channel offers the QoS of the ROS 2 publisher it mirrors
        // (the raw frame, not published on ROS 2, that of the per-tick topics).
        let qos = |reliable, depth| {
            BTreeMap::from([(
                "offered_qos_profiles".to_string(),
                offered_qos_profiles(reliable, depth),
            )])
        };
        let (sensor, event_qos, diag_qos) = (
            qos(false, SENSOR_DEPTH),
            qos(true, EVENTS_DEPTH),
            qos(true, DIAGNOSTICS_DEPTH),
        );
        let ns = cfg.namespace.trim_end_matches('/');
        let mut chan_qos = |schema_name: &str,
                            topic: String,
                            meta: &BTreeMap<String, String>|
         -> Result<u16, RecordError> {
            writer
                .add_channel(schema[schema_name], &topic, "cdr", meta)
                .map_err(&me)
        };
        let mut chan = |schema_name: &str, topic: String| chan_qos(schema_name, topic, &sensor);
        let imu = [
            chan("sensor_msgs/msg/Imu", format!("{ns}/truck/imu"))?,
            chan("sensor_msgs/msg/Imu", format!("{ns}/launcher/imu"))?,
        ];
        let accel = [
            chan(
                "geometry_msgs/msg/AccelStamped",
                format!("{ns}/truck/accel"),
            )?,
            chan(
                "geometry_msgs/msg/AccelStamped",
                format!("{ns}/launcher/accel"),
            )?,
        ];
        let twist = [
            chan(
                "geometry_msgs/msg/TwistStamped",
                format!("{ns}/truck/twist"),
            )?,
            chan(
                "geometry_msgs/msg/TwistStamped",
                format!("{ns}/launcher/twist"),
            )?,
        ];
        let platform = [
            chan(
                "geometry_msgs/msg/PoseStamped",
                format!("{ns}/platform/pose_setpoint"),
            )?,
            chan(
                "geometry_msgs/msg/TwistStamped",
                format!("{ns}/platform/twist_setpoint"),
            )?,
            chan(
                "geometry_msgs/msg/AccelStamped",
                format!("{ns}/platform/accel_setpoint"),
            )?,
            chan(
                "std_msgs/msg/Float64MultiArray",
                format!("{ns}/platform/actuator_commands"),
            )?,
        ];
        let frame = chan(MOTION_FRAME_SCHEMA, format!("{ns}/motion_frame"))?;
        let events = chan_qos(
            "launchsim_msgs/msg/LaunchEvent",
            format!("{ns}/events"),
            &event_qos,
        )?;
        let diagnostics = chan_qos(
            "diagnostic_msgs/msg/DiagnosticArray",
            "/diagnostics".into(),
            &diag_qos,
        )?;
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "launchsim".into(),
                metadata: cfg.metadata.clone(),
            })
            .map_err(&me)?;
        // What rosbag2's MCAP storage writes, read by `ros2 bag info`.
        writer
            .write_metadata(&mcap::records::Metadata {
                name: "rosbag2".into(),
                metadata: BTreeMap::from([(
                    "ROS_DISTRO".to_string(),
                    bridges::ros::built_distro().to_string(),
                )]),
            })
            .map_err(&me)?;
        let now = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        writer
            .attach(&mcap::Attachment {
                log_time: now,
                create_time: now,
                name: "profile.toml".into(),
                media_type: "application/toml".into(),
                data: std::borrow::Cow::Borrowed(cfg.profile_text.as_bytes()),
            })
            .map_err(&me)?;
        if let Some(text) = &cfg.platform_text {
            writer
                .attach(&mcap::Attachment {
                    log_time: now,
                    create_time: now,
                    name: "platform.toml".into(),
                    media_type: "application/toml".into(),
                    data: std::borrow::Cow::Borrowed(text.as_bytes()),
                })
                .map_err(&me)?;
        }
        Ok(Self {
            writer,
            ch: Channels {
                frame,
                imu,
                accel,
                twist,
                platform,
                events,
                diagnostics,
            },
            seq: 0,
            report: RecordReport {
                path: cfg.path.clone(),
                parts: 1,
                ..RecordReport::default()
            },
            frame_prefix: cfg.frame_prefix.clone(),
            dir: cfg
                .path
                .parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
            chunks: 0,
            part_frames: 0,
            health,
        })
    }

    /// Closes the current chunk; stops the recording if the disk is nearly full.
    fn flush(&mut self) {
        if self.report.stopped.is_some() {
            return;
        }
        if let Err(e) = self.writer.flush() {
            self.fail(e.to_string());
        }
        self.chunks += 1;
        let need = LOW_WATER_BYTES + 128 * self.chunks;
        if let Some(free) = free_bytes(&self.dir)
            && free < need
        {
            self.stop_early(format!(
                "{:.2} MB free on {} (the recorder stops below {:.2} MB)",
                free as f64 / 1e6,
                self.dir.display(),
                need as f64 / 1e6
            ));
        }
    }

    /// Writes the file's `launchsim.end` metadata and its summary and footer.
    fn close(&mut self, end: BTreeMap<String, String>) {
        if let Err(e) = self.writer.write_metadata(&mcap::records::Metadata {
            name: "launchsim.end".into(),
            metadata: end,
        }) {
            self.fail(e.to_string());
        }
        if let Err(e) = self.writer.finish() {
            self.fail(e.to_string());
        }
    }

    /// Ends the recording now with a complete file.
    fn stop_early(&mut self, reason: String) {
        let mut end = BTreeMap::new();
        end.insert("stopped early".into(), reason.clone());
        end.insert("frames".into(), self.report.frames.to_string());
        self.close(end);
        self.health.stop(&reason);
        self.report.stopped = Some(reason);
    }

    fn put(&mut self, channel: u16, time_ns: i64, data: &[u8]) {
        if self.report.stopped.is_some() {
            return;
        }
        self.seq = self.seq.wrapping_add(1);
        let t = time_ns.max(0) as u64;
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: t,
            publish_time: t,
        };
        match self.writer.write_to_known_channel(&header, data) {
            Ok(()) => self.report.messages += 1,
            Err(e) => self.fail(e.to_string()),
        }
    }

    fn fail(&mut self, e: String) {
        self.health.write_error(&e);
        self.report.write_errors += 1;
        if self.report.first_error.is_none() {
            self.report.first_error = Some(e);
        }
    }

    fn put_msg<T: serde::Serialize>(&mut self, channel: u16, time_ns: i64, msg: &T) {
        match encode(msg) {
            Ok(b) => self.put(channel, time_ns, &b),
            Err(e) => self.fail(format!("CDR: {e}")),
        }
    }

    fn frame(&mut self, f: &MotionFrame) {
        if self.report.stopped.is_some() {
            self.report.frames_not_recorded += 1;
            self.health.frame_not_recorded();
            return;
        }
        let mut msg = [0u8; MOTION_FRAME_CDR_LEN];
        motion_frame_cdr(f, &mut msg);
        self.put(self.ch.frame, f.wall_time_ns, &msg);
        self.report.frames += 1;
        self.part_frames += 1;
        let stamp = Time::from_ns(f.wall_time_ns);
        let vehicle = format!("{}vehicle", self.frame_prefix);
        let bodies = [
            (&f.truck, format!("{}truck_body", self.frame_prefix)),
            (&f.launcher, format!("{}launcher", self.frame_prefix)),
        ];
        for (i, (b, body_frame)) in bodies.iter().enumerate() {
            let (imu, accel, twist) = (self.ch.imu[i], self.ch.accel[i], self.ch.twist[i]);
            self.put_msg(imu, f.wall_time_ns, &imu_of(b, stamp, body_frame));
            self.put_msg(accel, f.wall_time_ns, &accel_of(b, stamp, &vehicle));
            self.put_msg(twist, f.wall_time_ns, &twist_of(b, stamp, &vehicle));
        }
        let base = format!("{}platform_base", self.frame_prefix);
        let p = &f.platform;
        let [c0, c1, c2, c3] = self.ch.platform;
        self.put_msg(c0, f.wall_time_ns, &platform_pose_of(p, stamp, &base));
        self.put_msg(c1, f.wall_time_ns, &platform_twist_of(p, stamp, &base));
        self.put_msg(c2, f.wall_time_ns, &platform_accel_of(p, stamp, &base));
        self.put_msg(c3, f.wall_time_ns, &actuator_command_of(p));
    }

    fn event(&mut self, e: &EventRecord) {
        let ch = self.ch.events;
        self.put_msg(ch, e.wall_time_ns, &launch_event_of(e));
    }

    fn diagnostics(&mut self, d: &Diagnostics) {
        let now = rt_core::pacing::realtime_ns();
        let msg = d.to_ros(Time::from_ns(now), &RosStats::default());
        let ch = self.ch.diagnostics;
        self.put_msg(ch, now, &msg);
    }
}

impl State {
    /// Closes this part (complete, its end metadata naming the next file)
    /// and opens the next, which starts with the frame of `first_tick`. Each
    /// part has the schemas, channels, metadata and attachments of the first,
    /// plus its `part`, `first tick` and `run` (the first file's name). If the
    /// next part cannot be opened, the recording stops there with the reason.
    fn next_part(&mut self, cfg: &RecorderConfig, first_tick: u64) {
        let part = self.report.parts + 1;
        let path = part_path(&cfg.path, part);
        let mut end = BTreeMap::new();
        end.insert(
            "continued in".into(),
            path.file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        );
        end.insert("frames".into(), self.part_frames.to_string());
        self.close(end);
        // Free this part's writer (its chunk index, its zstd context) before
        // the next one allocates its own, so that the next reuses that memory:
        // under mlockall every page the heap ever held stays resident, and two
        // writers alive at once raised the resident set by 0.7 MiB at each
        // split (scripts/soak). A writer on /dev/null holds the place.
        if let Ok(f) = File::create("/dev/null")
            && let Ok(w) = mcap::Writer::new(BufWriter::new(f))
        {
            drop(std::mem::replace(&mut self.writer, w));
        }
        let mut c = cfg.clone();
        c.path = path;
        c.metadata.insert("part".into(), part.to_string());
        c.metadata
            .insert("first tick".into(), first_tick.to_string());
        c.metadata.insert(
            "run".into(),
            cfg.path
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
        );
        match State::open(&c, self.health.clone()) {
            Ok(mut next) => {
                next.report = std::mem::take(&mut self.report);
                next.report.parts = part;
                next.seq = self.seq;
                *self = next;
            }
            Err(e) => {
                let why = format!("part {part} could not be opened: {e}");
                self.health.stop(&why);
                self.report.stopped = Some(why);
            }
        }
    }
}

/// Most events held for a later part (beyond, they are written into the
/// present one: a recorder that far behind is already losing frames).
const LATER_EVENTS: usize = 65_536;

/// Writes `e` into the present part, or keeps it for the part that will
/// hold its tick (at or after `next_split`).
fn file_event(
    state: &mut State,
    later: &mut Vec<EventRecord>,
    next_split: Option<u64>,
    e: EventRecord,
) {
    match next_split {
        Some(at) if e.tick >= at && later.len() < LATER_EVENTS => later.push(e),
        _ => state.event(&e),
    }
}

/// Starts the recorder: the file, its schemas, channels, metadata and
/// attachment are written before this returns (so a bad directory is an
/// error at start, not a silent loss).
pub fn spawn(cfg: RecorderConfig, ports: RecorderPorts) -> Result<Recorder, RecordError> {
    let mut state = State::open(&cfg, ports.health.clone())?;
    let stop = Arc::new(AtomicBool::new(false));
    let stop_in = stop.clone();
    let end_metadata = Arc::new(std::sync::Mutex::new(BTreeMap::new()));
    let end_in = end_metadata.clone();
    let flush_every = cfg.flush_every;
    let err_path = cfg.path.clone();
    let split = cfg.split_every_ticks.filter(|&n| n > 0);
    let handle = std::thread::Builder::new()
        .name("launchsim-recorder".into())
        .spawn(move || {
            let mut last_flush = Instant::now();
            let mut next_split = split;
            let mut indexer = cfg.indexer.clone().map(Indexer::new);
            // The first frame of the next part, while the split waits for
            // the events of the ticks before it, and since when.
            let mut held: Option<(MotionFrame, Instant)> = None;
            // Events of ticks the present part does not hold (the recorder
            // behind the loop), for the part that will: each part holds
            // the events of its own ticks, which its re-simulation checks.
            let mut later: Vec<EventRecord> = Vec::new();
            loop {
                let stopping = stop_in.load(Ordering::Acquire);
                let mut any = false;
                while let Some(e) = ports.events.pop() {
                    file_event(&mut state, &mut later, next_split, e);
                    any = true;
                }
                loop {
                    let (f, since) = match held.take() {
                        Some(h) => h,
                        None => match ports.frames.pop() {
                            Some(f) => (f, Instant::now()),
                            None => break,
                        },
                    };
                    if let Some(at) = next_split
                        && f.tick >= at
                    {
                        // Events come by another thread than frames: the
                        // part is closed once every event of a tick before
                        // `f` is in it (then taken: the acquire load first).
                        let covered = ports
                            .events_through
                            .as_ref()
                            .is_none_or(|w| w.load(Ordering::Acquire) >= f.tick);
                        if !covered && !stopping && since.elapsed() < SPLIT_WAIT {
                            held = Some((f, since));
                            break;
                        }
                        if !covered {
                            state.report.early_splits += 1;
                        }
                        while let Some(e) = ports.events.pop() {
                            file_event(&mut state, &mut later, next_split, e);
                        }
                        let closed = part_path(&cfg.path, state.report.parts);
                        state.next_part(&cfg, f.tick);
                        if let Some(ix) = &mut indexer {
                            ix.start(&closed);
                        }
                        next_split = split.map(|n| f.tick - f.tick % n + n);
                        for e in std::mem::take(&mut later) {
                            file_event(&mut state, &mut later, next_split, e);
                        }
                    }
                    state.frame(&f);
                    any = true;
                }
                if held.is_some() {
                    // Waiting for the control thread's next pass.
                    std::thread::sleep(Duration::from_millis(1));
                    continue;
                }
                while let Some(d) = ports.diagnostics.pop() {
                    state.diagnostics(&d);
                    any = true;
                }
                if last_flush.elapsed() >= flush_every {
                    state.flush();
                    last_flush = Instant::now();
                }
                if stopping && !any {
                    break;
                }
                if !any {
                    std::thread::sleep(Duration::from_millis(5));
                }
            }
            state.report.frames_lost = ports.frames.overflows();
            let last = part_path(&cfg.path, state.report.parts);
            // The last part is indexed once closed, and the report waits
            // for every indexer (the files are final when the run ends).
            let finish = |mut r: RecordReport, ix: Option<Indexer>| {
                if let Some(mut ix) = ix {
                    ix.start(&last);
                    ix.reap(true);
                    r.indexed = ix.indexed;
                    r.index_failures = ix.failures;
                }
                r.bytes = (1..=r.parts)
                    .map(|k| std::fs::metadata(part_path(&cfg.path, k)).map_or(0, |m| m.len()))
                    .sum::<u64>();
                r.cpu_ns = thread_cpu_ns();
                r
            };
            if state.report.stopped.is_some() {
                return finish(state.report, indexer);
            }
            // Events of ticks no part reached (the run's last): the last part.
            for e in later.drain(..) {
                state.event(&e);
            }
            let mut end = end_in.lock().map(|m| m.clone()).unwrap_or_default();
            end.insert("frames".into(), state.report.frames.to_string());
            end.insert("messages".into(), state.report.messages.to_string());
            end.insert(
                "frames not taken by the recorder".into(),
                state.report.frames_lost.to_string(),
            );
            end.insert(
                "events not taken by the recorder".into(),
                ports.events.overflows().to_string(),
            );
            end.insert("write errors".into(), state.report.write_errors.to_string());
            if state.report.early_splits > 0 {
                end.insert(
                    "parts closed before the events of their last ticks came".into(),
                    state.report.early_splits.to_string(),
                );
            }
            state.close(end);
            finish(state.report, indexer)
        })
        .map_err(|source| RecordError::Io {
            path: err_path.display().to_string(),
            source,
        })?;
    Ok(Recorder {
        stop,
        end_metadata,
        handle,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_stamps_match_known_dates() {
        assert_eq!(utc_stamp(0), "19700101T000000Z");
        assert_eq!(utc_stamp(951_782_400), "20000229T000000Z");
        assert_eq!(utc_stamp(1_797_163_200), "20261213T120000Z");
    }

    #[test]
    fn fnv1a_of_known_inputs() {
        assert_eq!(fnv1a64(b""), "cbf29ce484222325");
        assert_eq!(fnv1a64(b"a"), "af63dc4c8601ec8c");
    }

    #[test]
    fn file_names_carry_time_and_a_safe_profile_name() {
        let p = file_name(Path::new("/r"), 0, "my profile/x");
        assert_eq!(p, PathBuf::from("/r/19700101T000000Z-my_profile_x.mcap"));
    }
}
