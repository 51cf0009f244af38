//! The summary lines of a paced run's bridges: the outputs, the recorder,
//! the control thread, ROS 2, the iceoryx2 motion thread, the Foxglove view
//! and every bounded handoff's overflow (`launchsim run`, after the loop).

use std::fmt::Write as _;

use bridges::control::ControlReport;
use bridges::motion_thread::MotionThreadReport;
use bridges::ros::RosStats;
use recordings::recorder::RecordReport;

/// What a paced run reports besides the loop statistics.
pub(crate) struct BridgeReport {
    pub(crate) outputs: Vec<stations::outputs::thread::OutputReport>,
    pub(crate) record: Option<RecordReport>,
    pub(crate) control: ControlReport,
    pub(crate) ros: Option<RosStats>,
    pub(crate) motion: Option<MotionThreadReport>,
    pub(crate) view: Option<stations::foxglove_view::ViewReport>,
}

/// Appends the bridges' lines to a run's summary.
pub(crate) fn write_bridges(out: &mut String, b: &BridgeReport) {
    let c = &b.control;
    for o in &b.outputs {
        line!(out, "{}", crate::outputs::line(o));
    }
    if c.output_stalls > 0 {
        line!(
            out,
            "outputs: {} stall(s) of an output thread, its fault reported for it ({} retried: queue full)",
            c.output_stalls,
            c.output_stall_reports_retried
        );
    }
    if let Some(r) = &b.record {
        line!(
            out,
            "recording: {} ({} frames, {} messages, {:.1} MB, recorder CPU {:.2} s; {} frames not taken, {} write errors{})",
            r.path.display(),
            r.frames,
            r.messages,
            r.bytes as f64 / 1e6,
            r.cpu_ns as f64 / 1e9,
            r.frames_lost,
            r.write_errors,
            r.first_error
                .as_ref()
                .map_or(String::new(), |e| format!(": {e}"))
        );
        if r.parts > 1 {
            line!(
                out,
                "recording split into {} files: {} … {}",
                r.parts,
                r.path.display(),
                recordings::recorder::part_path(&r.path, r.parts).display()
            );
        }
        if r.indexed > 0 || !r.index_failures.is_empty() {
            line!(
                out,
                "recording: {} of {} files given message indexes{}",
                r.indexed,
                r.parts,
                r.index_failures
                    .iter()
                    .map(|f| format!("; {f}"))
                    .collect::<String>()
            );
        }
        if let Some(why) = &r.stopped {
            line!(
                out,
                "recording STOPPED before the end: {why}; the file is complete up to there, {} frames after it not recorded",
                r.frames_not_recorded
            );
        }
    }
    if let Some(v) = &b.view {
        line!(out, "{}", crate::view::line(v));
    }
    line!(
        out,
        "loop heap: {} system allocations, {} from the RT pool",
        rt_core::rt_alloc::system_allocations_on_rt_threads(),
        rt_core::rt_alloc::pool_allocations()
    );
    let (heap, in_use) = rt_core::rt_setup::heap_usage();
    line!(
        out,
        "process heap: {} KiB, {} KiB of it in use at the end",
        heap / 1024,
        in_use / 1024
    );
    line!(out, "bridges:");
    line!(
        out,
        "  commands: {} received, {} rejected at intake ({} by the rate limit); {} events published",
        c.intake.received,
        c.intake.rejected,
        c.intake.rate_limited,
        c.events
    );
    if c.flights_sent + c.flight_overflows > 0 {
        line!(
            out,
            "  flights: {} rounds flown off the loop, {} not taken by the flight thread, {} unfinished at the end",
            c.flights_sent,
            c.flight_overflows,
            c.flights_unfinished
        );
    }
    if let Some(m) = &b.motion {
        line!(
            out,
            "  iceoryx2: {} frames sent by the motion thread ({} waited a tick or more, at most {} at once), frame send failures {}, notify failures {}, event send failures {}, status send failures {}",
            m.sent,
            m.delayed,
            m.max_batch,
            m.send_failures,
            m.notify_failures,
            c.iox_event_failures,
            c.iox_status_failures
        );
    }
    if let Some(r) = &b.ros {
        line!(
            out,
            "  ROS 2: {} frames published of {} taken, {} events, {} service calls ({} succeeded), {} topic commands, {} write failures, {} commands not taken by the control thread",
            r.published,
            r.frames,
            r.events,
            r.service_calls,
            r.service_successes,
            r.topic_commands,
            r.write_failures,
            r.command_overflows
        );
        if r.name_clashes > 0 {
            line!(
                out,
                "  ROS 2: WARNING: {} other participant(s) declared a node of this node's name (see the warning at the time)",
                r.name_clashes
            );
        }
    }
    if let Some(d) = &c.last_diagnostics {
        let lost: Vec<String> = d
            .overflows
            .iter()
            .filter(|(_, v)| *v > 0)
            .map(|(n, v)| format!("{n} {v}"))
            .collect();
        if !lost.is_empty() {
            line!(out, "  overflows: {}", lost.join(", "));
        }
    }
}
