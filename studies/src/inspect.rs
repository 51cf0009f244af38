//! A recording read back for people: `launchsim inspect`'s summary
//! (metadata, topics, launches with their peaks, impacts, drops, the loop's
//! end-of-run figures) and its figures (`--plot DIR`): every launch's
//! motion aligned at its tick, and the impacts on the range/deviation plane.

use std::fmt::Write as _;
use std::path::Path;

use bridges::ros::msgs::LaunchEvent;
use bridges::wire::{command_kind, event_kind};
use recordings::reader::Recording;

use crate::plot::{Figure, PALETTE, Panel, Series, Written};
use crate::study::{Result, StudyError};

/// `writeln!` into a `String` (which cannot fail).
macro_rules! line {
    ($out:expr, $($t:tt)*) => {{
        let _ = writeln!($out, $($t)*);
    }};
}

/// The ticks at which the recording's launches took effect (fires and
/// programs' shots, as applied).
pub fn launches(rec: &Recording) -> Vec<u64> {
    rec.events
        .iter()
        .filter(|e| {
            e.kind as u32 == event_kind::APPLIED
                && matches!(
                    e.command_kind as u32,
                    command_kind::FIRE | command_kind::PROGRAM
                )
        })
        .map(|e| e.tick)
        .collect()
}

/// The recording's `ROUND_IMPACT` events.
pub fn impacts(rec: &Recording) -> Vec<&LaunchEvent> {
    rec.events
        .iter()
        .filter(|e| e.kind as u32 == event_kind::ROUND_IMPACT)
        .collect()
}

/// The summary of `rec`, read from `name`.
pub fn summary(name: &str, rec: &Recording) -> String {
    let mut out = String::new();
    let meta = rec.metadata.get("launchsim");
    line!(out, "{name}");
    if let Some(m) = meta {
        for k in [
            "profile",
            "dt_ns",
            "ticks",
            "overrun policy",
            "host",
            "launchsim version",
        ] {
            if let Some(v) = m.get(k) {
                line!(out, "  {k}: {v}");
            }
        }
    } else {
        line!(out, "  (no launchsim metadata: not a launchsim recording?)");
    }
    let (t0, t1) = match (rec.frames.first(), rec.frames.last()) {
        (Some(a), Some(b)) => (a.wall_time_ns, b.wall_time_ns),
        _ => (0, 0),
    };
    let secs = (t1 - t0).max(0) as f64 / 1e9;
    line!(
        out,
        "  duration {secs:.3} s, {} frames{}",
        rec.frames.len(),
        match (&rec.damage, rec.complete) {
            (Some(d), _) => format!(", ends early: {d} (launchsim recover makes it indexed)"),
            (None, false) => ", no footer (launchsim recover makes it indexed)".into(),
            _ => String::new(),
        }
    );
    line!(out, "topics:");
    for (t, n) in &rec.counts {
        let rate = if secs > 0.0 { *n as f64 / secs } else { 0.0 };
        line!(out, "  {t:<32} {n:>8} messages {rate:>9.1} /s");
    }
    let launches = launches(rec);
    line!(out, "launches: {}", launches.len());
    for (i, &t) in launches.iter().enumerate() {
        let end = launches.get(i + 1).copied().unwrap_or(u64::MAX);
        let mut p = rt_core::summary::Peaks::default();
        for f in rec.frames.iter().filter(|f| f.tick >= t && f.tick < end) {
            p.note(f);
        }
        line!(out, "  launch {} at tick {t}:", i + 1);
        for line in p.to_string().lines().skip(1) {
            line!(out, "    {line}");
        }
    }
    let impacts = impacts(rec);
    if !impacts.is_empty() {
        line!(
            out,
            "round impacts: {} (deviation + = right of the aim)",
            impacts.len()
        );
        line!(
            out,
            "  round tube  exit tick  range [m]  deviation [m]  flight [s]"
        );
        for e in &impacts {
            line!(
                out,
                "  {:>5} {:>4} {:>10} {:>10.1} {:>14.2} {:>11.2}",
                e.shot,
                e.tube,
                e.tick,
                e.range_m,
                e.deviation_m,
                e.time_of_flight_s
            );
        }
    }
    let dropped: Vec<String> = rec
        .events
        .iter()
        .filter(|e| e.kind as u32 == event_kind::DROPPED)
        .map(|e| format!("{} from tick {}", e.count, e.tick))
        .collect();
    line!(
        out,
        "dropped ticks: {}",
        if dropped.is_empty() {
            "none".into()
        } else {
            dropped.join(", ")
        }
    );
    if let Some(end) = rec.metadata.get("launchsim.end") {
        line!(out, "loop and recorder (end of run):");
        for (k, v) in end {
            line!(out, "  {k}: {v}");
        }
    } else {
        line!(
            out,
            "loop and recorder: no end-of-run metadata (the run did not end cleanly)"
        );
    }
    out
}

/// Launches drawn in the figure (one colour each).
pub const MAX_PLOTTED_LAUNCHES: usize = 6;

/// Seconds drawn before each launch and at most after it.
const BEFORE_S: f64 = 0.2;
const AFTER_S: f64 = 4.0;

/// Writes `DIR/launches.{png,svg}` (each launch's motion from 0.2 s before
/// it to 4 s after or the next launch, aligned at its tick) and, if rounds
/// were flown, `DIR/impacts.{png,svg}`.
pub fn plot(name: &str, rec: &Recording, dir: &Path) -> Result<Vec<Written>> {
    std::fs::create_dir_all(dir).map_err(|source| StudyError::Io {
        what: format!("--plot {}", dir.display()),
        source,
    })?;
    let dt_ns: u64 = rec
        .metadata
        .get("launchsim")
        .and_then(|m| m.get("dt_ns"))
        .and_then(|v| v.parse().ok())
        .unwrap_or(1_000_000);
    let dt = dt_ns as f64 * 1e-9;
    let ticks = launches(rec);
    if ticks.is_empty() && rec.frames.is_empty() {
        return Err(StudyError::Invalid(format!(
            "{name}: no frames and no launches to plot"
        )));
    }
    type Pick = fn(&rt_core::MotionFrame) -> f64;
    let quantities: [(&str, &str, Pick); 6] = [
        ("truck body: vertical acceleration", "m/s²", |f| {
            f.truck.acceleration_m_per_s2[2]
        }),
        ("truck body: pitch rate", "rad/s", |f| {
            f.truck.angular_velocity_rad_per_s[1]
        }),
        ("launcher: pitch rate", "rad/s", |f| {
            f.launcher.angular_velocity_rad_per_s[1]
        }),
        ("launcher: pitch acceleration", "rad/s²", |f| {
            f.launcher.angular_acceleration_rad_per_s2[1]
        }),
        ("platform: heave setpoint", "m", |f| {
            f.platform.position_m[2]
        }),
        ("platform: pitch setpoint", "rad", |f| f.platform.rpy_rad[1]),
    ];
    // A recording without launches: the whole run, as one trace.
    let windows: Vec<(String, u64, u64, u64)> = if ticks.is_empty() {
        let (a, b) = (rec.frames[0].tick, rec.frames[rec.frames.len() - 1].tick);
        vec![("the run (no launch)".into(), a, a, b)]
    } else {
        ticks
            .iter()
            .enumerate()
            .take(MAX_PLOTTED_LAUNCHES)
            .map(|(i, &t)| {
                let next = ticks.get(i + 1).copied().unwrap_or(u64::MAX);
                let from = t.saturating_sub((BEFORE_S / dt) as u64);
                let to = next.min(t + (AFTER_S / dt) as u64);
                (
                    format!("launch {} at {:.3} s", i + 1, t as f64 * dt),
                    t,
                    from,
                    to,
                )
            })
            .collect()
    };
    let panels = quantities
        .iter()
        .map(|(title, unit, pick)| Panel {
            title: (*title).into(),
            x_label: "t after the launch [s]".into(),
            y_label: (*unit).into(),
            series: windows
                .iter()
                .enumerate()
                .map(|(k, (label, at, from, to))| {
                    let fr: Vec<_> = rec
                        .frames
                        .iter()
                        .filter(|f| f.tick >= *from && f.tick < *to)
                        .collect();
                    Series::line(
                        label.clone(),
                        fr.iter()
                            .map(|f| (f.tick as f64 - *at as f64) * dt)
                            .collect(),
                        fr.iter().map(|f| pick(f)).collect(),
                        PALETTE[k % PALETTE.len()],
                    )
                })
                .collect(),
            hlines: Vec::new(),
            x_names: None,
        })
        .collect();
    let model = rec
        .metadata
        .get("launchsim")
        .and_then(|m| m.get("profile"))
        .cloned()
        .unwrap_or_else(|| "?".into());
    let mut written = vec![
        Figure {
            title: format!(
                "{name}: {} launch(es), profile {model}{}",
                ticks.len(),
                if ticks.len() > MAX_PLOTTED_LAUNCHES {
                    format!(" (the first {MAX_PLOTTED_LAUNCHES} drawn)")
                } else {
                    String::new()
                }
            ),
            panels,
            columns: 2,
            panel_px: (560, 340),
        }
        .write(&dir.join("launches"))?,
    ];
    let impacts = impacts(rec);
    if !impacts.is_empty() {
        let panel = crate::bm21::impact_panel(vec![Series::points(
            format!("{} rounds", impacts.len()),
            impacts.iter().map(|e| e.range_m).collect(),
            impacts.iter().map(|e| e.deviation_m).collect(),
            PALETTE[1],
        )]);
        written.push(
            Figure {
                title: format!("{name}: round impacts"),
                panels: vec![panel],
                columns: 1,
                panel_px: (720, 480),
            }
            .write(&dir.join("impacts"))?,
        );
    }
    Ok(written)
}
