//! `launchsim replay FILE`: republishes a recording's frames on iceoryx2 and
//! ROS 2 as they were recorded (same bytes, same header stamps), paced on
//! CLOCK_MONOTONIC with absolute deadlines at the recorded tick rate times
//! the rate, between a start and an end, once or looping, until the stop
//! signal. `launchsim pause | resume | step` (iceoryx2 commands) and the ROS 2
//! Trigger services `~/pause`, `~/resume`, `~/step` hold, continue and
//! single-step it; each is acknowledged (on `launchsim/events`, in the
//! service reply). A topic selection picks what is republished (the frame
//! stream, the per-tick body topics and the platform setpoints); the
//! recorded events go out with the frames of their ticks. The setpoints are
//! replayed as recorded (they passed the safety gate when they were made).

use std::sync::atomic::Ordering;

use bridges::iox::{self, ControlPorts, MotionPublisher};
use bridges::ros::{self, RosConfig, RosPorts};
use bridges::wire::{CommandRecord, EventRecord, command_kind, event_kind, reason};
use recordings::reader::Recording;
use rt_core::command::Handoff;
use rt_core::executive::FrameSink;
use rt_core::pacing::{monotonic_ns, sleep_until_ns};
use rt_core::time::parse_duration_ns;

use crate::error::{Error, Result, invalid};
use crate::progress::Progress;
use crate::signal::{install_stop_signal, stop_flag};

/// How to replay.
#[derive(Clone, Debug)]
pub struct ReplayOptions {
    /// Speed: 1 = as recorded (0.01 to 100).
    pub rate: f64,
    /// Start over at the end until stopped.
    pub repeat: bool,
    /// Hold before the first frame until `resume` (or `step`): subscribers
    /// can connect first, an instructor can start it on cue.
    pub paused: bool,
    /// First sim time to replay (`5s`, `1500ms`).
    pub start: Option<String>,
    /// Last sim time to replay.
    pub end: Option<String>,
    /// Publish on iceoryx2.
    pub iceoryx: bool,
    /// The ROS 2 node, if any (its topic selection is made here, from `topics`).
    pub ros: Option<RosConfig>,
    /// Republish only these recorded topics; `None`: all.
    pub topics: Option<Vec<String>>,
    /// Serve the live Foxglove view of the replayed frames and events.
    pub foxglove: Option<crate::view::ViewOptions>,
}

/// Replays `rec` (read from `name`); `progress` hears (sim time replayed,
/// sim time in all) in ns. Gives the summary line.
pub fn replay(
    name: &str,
    rec: &Recording,
    a: ReplayOptions,
    progress: Progress<'_>,
) -> Result<String> {
    if !(a.rate.is_finite() && (0.01..=100.0).contains(&a.rate)) {
        invalid!("--rate {}: must lie in [0.01, 100]", a.rate);
    }
    let dt_ns: u64 = rec
        .metadata
        .get("launchsim")
        .and_then(|m| m.get("dt_ns"))
        .ok_or_else(|| {
            Error::Invalid(format!(
                "{name}: not a launchsim recording (no dt_ns metadata)"
            ))
        })?
        .parse()
        .map_err(|e| Error::Invalid(format!("{name}: metadata dt_ns: {e}")))?;
    let bound = |s: &Option<String>, what: &str| -> Result<Option<u64>> {
        s.as_ref()
            .map(|t| parse_duration_ns(t).map_err(|e| Error::Invalid(format!("{what} {t}: {e}"))))
            .transpose()
    };
    let (start, end) = (bound(&a.start, "--start")?, bound(&a.end, "--end")?);
    let frames: Vec<_> = rec
        .frames
        .iter()
        .filter(|f| {
            start.is_none_or(|s| f.sim_time_ns >= s) && end.is_none_or(|e| f.sim_time_ns <= e)
        })
        .copied()
        .collect();
    if frames.is_empty() {
        invalid!("{name}: no frames between --start and --end");
    }
    let period = ((dt_ns as f64) / a.rate).round().max(1.0) as u64;
    // --topics: recorded names; the iceoryx2 stream is `<ns>/motion_frame`,
    // the ROS ones `<ns>/<body>/<kind>` and `<ns>/platform/<setpoint>`.
    let frame_topic = rec
        .counts
        .keys()
        .find(|t| t.ends_with("/motion_frame"))
        .cloned();
    let ros_names = [
        "truck/imu",
        "launcher/imu",
        "truck/accel",
        "launcher/accel",
        "truck/twist",
        "launcher/twist",
        "platform/pose_setpoint",
        "platform/twist_setpoint",
        "platform/accel_setpoint",
        "platform/actuator_commands",
    ];
    let (want_iox, ros_topics) = match &a.topics {
        None => (true, None),
        Some(list) => {
            for t in list {
                if !rec.counts.contains_key(t) {
                    invalid!(
                        "--topics {t}: not in {name} (it has: {})",
                        rec.counts.keys().cloned().collect::<Vec<_>>().join(", ")
                    );
                }
                let known = frame_topic.as_deref() == Some(t.as_str())
                    || ros_names.iter().any(|n| t.ends_with(&format!("/{n}")));
                if !known {
                    invalid!(
                        "--topics {t}: replay republishes the frame and the per-tick ROS topics only"
                    );
                }
            }
            let ros: Vec<String> = ros_names
                .iter()
                .filter(|n| list.iter().any(|t| t.ends_with(&format!("/{n}"))))
                .map(|n| n.to_string())
                .collect();
            (
                frame_topic.as_ref().is_some_and(|f| list.contains(f)),
                Some(ros),
            )
        }
    };
    let ros_bridge = match a.ros.clone() {
        None => None,
        Some(mut cfg) => {
            cfg.topics = ros_topics;
            let ports = RosPorts {
                frames: Handoff::new(8192),
                events: Handoff::new(256),
                diagnostics: Handoff::new(4),
                commands: Handoff::new(256),
            };
            let handles = (
                ports.frames.clone(),
                ports.events.clone(),
                ports.commands.clone(),
            );
            Some((ros::spawn(cfg, ports)?, handles))
        }
    };
    // A view that cannot start (its port taken) is a warning, as in a run.
    let view = a.foxglove.as_ref().and_then(|o| {
        replay_view(o, name, rec, dt_ns, frame_topic.as_deref(), a.ros.as_ref())
            .map_err(|e| eprintln!("launchsim: no live view: {e}"))
            .ok()
    });
    let node = if a.iceoryx {
        Some(iox::node("launchsim-replay")?)
    } else {
        None
    };
    let mut publisher = match &node {
        Some(n) => Some(MotionPublisher::create(n, period)?),
        None => None,
    };
    let control = match &node {
        Some(n) => Some(ControlPorts::create(n)?),
        None => None,
    };
    let seq = std::cell::Cell::new(0u64);
    let ros_events = ros_bridge.as_ref().map(|(_, (_, e, _))| e.clone());
    let ros_commands = ros_bridge.as_ref().map(|(_, (_, _, c))| c.clone());
    let answer = |c: &CommandRecord, ok: bool, tick: u64, text: &str| {
        seq.set(seq.get() + 1);
        {
            let mut e = EventRecord {
                kind: if ok {
                    event_kind::APPLIED
                } else {
                    event_kind::REJECTED
                },
                seq: seq.get(),
                tick,
                sim_time_ns: tick.saturating_mul(dt_ns),
                wall_time_ns: rt_core::pacing::realtime_ns(),
                sender: c.sender,
                request_id: c.request_id,
                command_kind: c.kind,
                reason: if ok { reason::NONE } else { reason::MALFORMED },
                shots: 1,
                ..EventRecord::default()
            };
            e.set_text(text);
            if let Some(p) = &control {
                let _ = p.publish_event(&e);
                p.notify_events();
            }
            // The ROS thread answers its Trigger calls from these.
            if let Some(h) = &ros_events {
                h.push(e);
            }
        }
    };
    install_stop_signal();
    let stop = stop_flag();
    let span = frames[frames.len() - 1].sim_time_ns - frames[0].sim_time_ns;
    let (mut sent, mut lost) = (0u64, 0u64);
    let mut next_progress = 0;
    // Recorded events go out again when the frame of their tick does
    // (renumbered with the replay's own acknowledgements).
    let events: Vec<EventRecord> = rec
        .events
        .iter()
        .filter(|e| e.kind as u32 != event_kind::STATE)
        .map(ros::record_of_event)
        .collect();
    let republish = |e: &EventRecord| {
        seq.set(seq.get() + 1);
        let mut e = *e;
        e.seq = seq.get();
        e.wall_time_ns = rt_core::pacing::realtime_ns();
        if let Some(p) = &control {
            let _ = p.publish_event(&e);
            p.notify_events();
        }
        if let Some(h) = &ros_events {
            h.push(e);
        }
        if let Some((_, ports)) = &view {
            ports.events.push(e);
        }
    };
    let mut paused = a.paused;
    'outer: loop {
        let mut next_event = events.partition_point(|e| e.tick < frames[0].tick);
        let mut t0 = monotonic_ns() + period;
        for (i, f) in frames.iter().enumerate() {
            // Commands: pause holds before this frame; step publishes one
            // frame and holds again; resume re-anchors the clock here.
            let mut step = false;
            loop {
                if stop.load(Ordering::Relaxed) {
                    break 'outer;
                }
                while let Some(c) = control
                    .as_ref()
                    .and_then(|p| p.next_command().ok().flatten())
                    .or_else(|| ros_commands.as_ref().and_then(|h| h.pop()))
                {
                    match c.kind {
                        command_kind::PAUSE => {
                            paused = true;
                            answer(&c, true, f.tick, &format!("paused before tick {}", f.tick));
                        }
                        command_kind::RESUME => {
                            paused = false;
                            answer(&c, true, f.tick, &format!("resumed at tick {}", f.tick));
                        }
                        command_kind::STEP if paused => {
                            step = true;
                            answer(&c, true, f.tick, &format!("stepped to tick {}", f.tick));
                        }
                        command_kind::STEP => {
                            answer(&c, false, f.tick, "step needs a paused replay")
                        }
                        _ => answer(
                            &c,
                            false,
                            f.tick,
                            "a replay takes pause, resume and step only",
                        ),
                    }
                }
                if !paused || step {
                    break;
                }
                match &control {
                    Some(p) => p.wait_for_commands(std::time::Duration::from_millis(10)),
                    None => std::thread::sleep(std::time::Duration::from_millis(10)),
                }
                // Resuming goes on from here, not from where the clock was.
                t0 = monotonic_ns() + period - i as u64 * period;
            }
            if !paused {
                sleep_until_ns(t0 + i as u64 * period);
            }
            if want_iox && let Some(p) = publisher.as_mut() {
                p.publish(f);
            }
            while let Some(e) = events.get(next_event).filter(|e| e.tick <= f.tick) {
                republish(e);
                next_event += 1;
            }
            if let Some((_, (h, _, _))) = &ros_bridge
                && !h.push(*f)
            {
                lost += 1;
            }
            if let Some((_, ports)) = &view {
                ports.frames.push(*f);
            }
            sent += 1;
            let now = monotonic_ns();
            if now >= next_progress {
                progress(f.sim_time_ns - frames[0].sim_time_ns, span);
                next_progress = now + 100_000_000;
            }
        }
        if !a.repeat {
            break;
        }
    }
    progress(span, span);
    if let Some((b, _)) = ros_bridge {
        let _ = b.finish();
    }
    let mut line = format!(
        "replay: {sent} frames republished at {}× ({} iceoryx2 send failures, {lost} not taken by the ROS thread)",
        a.rate,
        publisher.as_ref().map_or(0, |p| p.send_failures)
    );
    if let Some((v, ports)) = view {
        let (frames_lost, events_lost) = (ports.frames.overflows(), ports.events.overflows());
        let r = v.finish().map_err(|_| Error::Panicked("Foxglove view"))?;
        line.push_str(&format!(
            "\n{} ({frames_lost} frames and {events_lost} events not taken by it)",
            crate::view::line(&r)
        ));
    }
    drop(publisher);
    drop(node);
    Ok(line)
}

/// The view of a replay: the platform from the recording's `platform.toml`
/// (none if it has none), the topics under the recording's namespace.
fn replay_view(
    o: &crate::view::ViewOptions,
    name: &str,
    rec: &Recording,
    dt_ns: u64,
    frame_topic: Option<&str>,
    ros: Option<&RosConfig>,
) -> Result<(
    stations::foxglove_view::FoxgloveView,
    stations::foxglove_view::ViewPorts,
)> {
    let platform = rec
        .attachments
        .iter()
        .find(|(n, _)| n == "platform.toml")
        .map(|(_, d)| String::from_utf8_lossy(d).into_owned())
        .map(|text| {
            motion_profiles::platform::platform_from_text(
                &format!("{name}: platform.toml"),
                &text,
                dt_ns,
            )
        })
        .transpose()?;
    let namespace = frame_topic
        .and_then(|t| t.strip_suffix("/motion_frame"))
        .unwrap_or("/launchsim")
        .to_string();
    let prefix = ros.map_or_else(|| "launchsim_".to_string(), |r| r.frame_prefix.clone());
    let cfg = crate::view::config_for(
        o,
        dt_ns,
        platform.as_ref().map(|p| &p.config),
        namespace,
        prefix,
    );
    let ports = stations::foxglove_view::ViewPorts {
        frames: Handoff::new(2048),
        events: Handoff::new(4096),
    };
    let handles = stations::foxglove_view::ViewPorts {
        frames: ports.frames.clone(),
        events: ports.events.clone(),
    };
    let v =
        stations::foxglove_view::spawn(cfg, ports).map_err(|e| Error::Invalid(e.to_string()))?;
    eprintln!("launchsim: Foxglove live view on ws://{}", v.addr());
    Ok((v, handles))
}
