//! `launchsim resim` and `launchsim recover`: re-simulating a recording
//! offline bit for bit, and closing a recording that lost its end.

use std::path::PathBuf;

use anyhow::{Context, Result, anyhow, bail};
use clap::Args;

use bridges::wire::{command_kind, event_kind};
use motion_profiles::ModelVisitor;
use recordings::reader;
use rt_core::command::{CommandKind, Event, Handoff, StampedCommand};
use rt_core::executive::{Executive, RunLog};
use rt_core::model::RoundExit;
use rt_core::{Model, MotionFrame};

use crate::client::ClientError;

/// `launchsim resim`.
#[derive(Args, Clone, Debug)]
pub struct ResimArgs {
    /// The recording.
    pub file: PathBuf,
}

/// `launchsim inspect`.
#[derive(Args, Clone, Debug)]
pub struct InspectArgs {
    /// The recording.
    pub file: PathBuf,
    /// Export one topic as CSV to stdout (the raw frame topic `<ns>/motion_frame`).
    #[arg(long, value_name = "TOPIC")]
    pub csv: Option<String>,
}

/// `launchsim recover`.
#[derive(Args, Clone, Debug)]
pub struct RecoverArgs {
    /// The damaged recording.
    pub file: PathBuf,
    /// Where to write the recovered file (default: FILE with `.recovered.mcap`).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
}

/// The run log of a recording: the commands as they took effect, in order,
/// and the dropped tick ranges, from its event stream.
pub fn run_log(events: &[bridges::ros::msgs::LaunchEvent]) -> RunLog {
    let mut log = RunLog::default();
    for e in events {
        match e.kind as u32 {
            event_kind::APPLIED => log.commands.push(StampedCommand {
                tick: e.tick,
                kind: match bridges::wire::command_kind_of(e.command_kind as u32) {
                    // A launch at one of the profile programs' layings.
                    Some(CommandKind::Fire) if e.count > 0 => {
                        CommandKind::FireLaid(e.count.min(u8::MAX as u64) as u8)
                    }
                    k => k.unwrap_or(CommandKind::Fire),
                },
                id: log.commands.len() as u64 + 1,
            }),
            event_kind::DROPPED => log.drops.push((e.tick, e.count)),
            _ => {}
        }
    }
    log
}

struct Resim {
    last_tick: u64,
    log: RunLog,
    cueing: rt_core::cueing::Cueing,
}

/// A re-simulation's frames and the rounds that left their tubes.
type Resimulated = (Vec<MotionFrame>, Vec<(u64, RoundExit)>);

impl ModelVisitor for Resim {
    type Output = Result<Resimulated>;
    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let events = Handoff::new(1 << 16);
        let mut exec = Executive::new(model, self.last_tick, None, events.clone())
            .with_platform(self.cueing)?;
        // Frames and events, taken as they come (the event handoff is bounded).
        struct Sink<'a> {
            frames: Vec<MotionFrame>,
            exits: Vec<(u64, RoundExit)>,
            events: &'a Handoff<Event>,
        }
        impl Sink<'_> {
            fn take_events(&mut self) {
                while let Some(e) = self.events.pop() {
                    if let Event::RoundExit { tick, exit } = e {
                        self.exits.push((tick, exit));
                    }
                }
            }
        }
        impl rt_core::FrameSink for Sink<'_> {
            fn publish(&mut self, f: &MotionFrame) -> bool {
                self.take_events();
                self.frames.push(*f);
                true
            }
        }
        let mut sink = Sink {
            frames: Vec::new(),
            exits: Vec::new(),
            events: &events,
        };
        exec.replay_log(&self.log, 0, &mut sink);
        sink.take_events();
        Ok((sink.frames, sink.exits))
    }
}

/// Compares the recorded `ROUND_IMPACT` events with the re-simulated
/// rounds flown again; gives how many were compared.
fn compare_impacts(
    name: &str,
    profile: &motion_profiles::Profile,
    events: &[bridges::ros::msgs::LaunchEvent],
    exits: &[(u64, RoundExit)],
    complete: bool,
    flights: bool,
) -> Result<usize> {
    let recorded: Vec<_> = events
        .iter()
        .filter(|e| e.kind as u32 == event_kind::ROUND_IMPACT)
        .collect();
    // A complete recording of a run that flew its rounds holds every
    // impact, less the items its OVERFLOW events say were lost (an exit or
    // an impact among them), and never one twice.
    let lost: u64 = events
        .iter()
        .filter(|e| e.kind as u32 == event_kind::OVERFLOW)
        .map(|e| e.count)
        .sum();
    if complete && flights && (recorded.len() as u64).saturating_add(lost) < exits.len() as u64 {
        return Err(ClientError {
            message: format!(
                "resim: {} rounds left their tubes in the re-simulation but the recording has {} impacts and counts {lost} items lost",
                exits.len(),
                recorded.len()
            ),
            code: 1,
        }
        .into());
    }
    let mut seen = std::collections::BTreeSet::new();
    if let Some(e) = recorded.iter().find(|e| !seen.insert((e.tick, e.shot))) {
        return Err(ClientError {
            message: format!(
                "resim: round {} (exit tick {}) has two impacts in the recording",
                e.shot, e.tick
            ),
            code: 1,
        }
        .into());
    }
    if recorded.is_empty() {
        return Ok(0);
    }
    let fly = motion_profiles::flight_of(profile).ok_or_else(|| {
        anyhow!("{name}: round impacts recorded, but the profile's model has no flight model")
    })?;
    let differ = |message: String| -> anyhow::Error { ClientError { message, code: 1 }.into() };
    for e in &recorded {
        let Some((_, exit)) = exits
            .iter()
            .find(|(t, x)| *t == e.tick && x.round == e.shot)
        else {
            return Err(differ(format!(
                "resim: round {} (exit tick {}) is recorded but did not leave its tube in the re-simulation",
                e.shot, e.tick
            )));
        };
        let i = fly(exit);
        let pairs = [
            ("tube", e.tube as f64, exit.tube as f64),
            ("elevation_rad", e.elevation_rad, exit.elevation_rad),
            ("traverse_rad", e.traverse_rad, exit.traverse_rad),
            ("range_m", e.range_m, i.range_m),
            ("deviation_m", e.deviation_m, i.deviation_m),
            ("time_of_flight_s", e.time_of_flight_s, i.time_of_flight_s),
        ];
        if let Some((k, a, b)) = pairs.iter().find(|(_, a, b)| a.to_bits() != b.to_bits()) {
            return Err(differ(format!(
                "resim: round {} (exit tick {}) differs: {k} {a} recorded vs {b} re-simulated",
                e.shot, e.tick
            )));
        }
    }
    Ok(recorded.len())
}

/// `launchsim resim FILE`.
pub fn resim(a: ResimArgs) -> Result<()> {
    let rec = reader::read_file(&a.file)?;
    let name = a.file.display().to_string();
    let meta = rec
        .metadata
        .get("launchsim")
        .ok_or_else(|| anyhow!("{name}: not a launchsim recording (no `launchsim` metadata)"))?;
    let num = |k: &str| -> Result<u64> {
        meta.get(k)
            .ok_or_else(|| anyhow!("{name}: metadata `{k}` missing"))?
            .parse()
            .with_context(|| format!("{name}: metadata `{k}`"))
    };
    let (dt_ns, ticks) = (num("dt_ns")?, num("ticks")?);
    if ticks == 0 {
        bail!("{name}: metadata `ticks` is 0");
    }
    let attachment = |file: &str| {
        rec.attachments
            .iter()
            .find(|(n, _)| n == file)
            .map(|(_, d)| String::from_utf8_lossy(d).into_owned())
            .ok_or_else(|| anyhow!("{name}: the attachment {file} is missing"))
    };
    let text = attachment("profile.toml")?;
    let profile = motion_profiles::profile::from_text(&format!("{name}: profile.toml"), &text)?;
    let platform_text = attachment("platform.toml")?;
    let platform = motion_profiles::platform::platform_from_text(
        &format!("{name}: platform.toml"),
        &platform_text,
        dt_ns,
    )?;
    if rec.frames.is_empty() {
        match &rec.damage {
            Some(d) => bail!("{name}: no frames before the file is damaged: {d}"),
            None => bail!("{name}: no frames recorded"),
        }
    }
    let log = run_log(&rec.events);
    let job = Resim {
        last_tick: ticks - 1,
        log: log.clone(),
        cueing: crate::run::cueing(&platform, dt_ns)?,
    };
    let (want, exits) = motion_profiles::build(&profile, dt_ns, job)??;
    let mut w = want.iter().peekable();
    for (i, got) in rec.frames.iter().enumerate() {
        while w.next_if(|f| f.tick < got.tick).is_some() {}
        let Some(exp) = w.next() else {
            return Err(ClientError {
                message: format!(
                    "resim: recorded frame {i} has tick {} beyond the re-simulation's last",
                    got.tick
                ),
                code: 1,
            }
            .into());
        };
        if let Some(d) = got.first_difference(exp) {
            return Err(ClientError {
                message: format!(
                    "resim: tick {} (frame {i}) differs: {d} (recorded vs re-simulated)",
                    got.tick
                ),
                code: 1,
            }
            .into());
        }
    }
    let complete = rec.complete && rec.damage.is_none();
    // Only the rounds that left while the recorded run ran (it may have been
    // stopped before its planned end): before its STOPPING event's tick,
    // else (no such event: it crashed) up to its last frame.
    let end = rec
        .events
        .iter()
        .find(|e| e.kind as u32 == event_kind::STATE && e.reason == bridges::wire::state::STOPPING)
        .map_or(rec.frames[rec.frames.len() - 1].tick + 1, |e| e.tick);
    let exits: Vec<(u64, RoundExit)> = exits.into_iter().filter(|(t, _)| *t < end).collect();
    // Runs with --no-flights say so in their metadata.
    let flights = meta.get("flights").is_none_or(|v| v != "off");
    let impacts = compare_impacts(&name, &profile, &rec.events, &exits, complete, flights)?;
    let first = rec.frames[0].tick;
    let last = rec.frames[rec.frames.len() - 1].tick;
    out!(
        "resim: {} recorded frames (ticks {first} to {last}){} identical to the re-simulation; {} commands, {} dropped ranges replayed{}",
        rec.frames.len(),
        match impacts {
            0 => String::new(),
            n => format!(" and {n} round impacts"),
        },
        log.commands.len(),
        log.drops.len(),
        match (&rec.damage, rec.complete) {
            (Some(d), _) => format!("; the recording ends early: {d}"),
            (None, false) => "; the recording has no footer (not closed)".into(),
            _ => String::new(),
        }
    );
    Ok(())
}

/// `launchsim recover FILE`.
pub fn recover(a: RecoverArgs) -> Result<()> {
    let out = a.output.clone().unwrap_or_else(|| {
        let mut p = a.file.clone().into_os_string();
        p.push(".recovered.mcap");
        PathBuf::from(p)
    });
    if out == a.file {
        bail!("--output must differ from the input");
    }
    let (n, damage) =
        reader::copy(&a.file, &out, |_, _| {}).map_err(|e| anyhow!("{}: {e}", a.file.display()))?;
    out!(
        "recover: {n} messages written to {}{}",
        out.display(),
        damage.map_or(String::new(), |d| format!(
            " (the input ends in a damaged record: {d})"
        ))
    );
    Ok(())
}

/// `launchsim inspect FILE`.
pub fn inspect(a: InspectArgs) -> Result<()> {
    let rec = reader::read_file(&a.file)?;
    let name = a.file.display().to_string();
    if let Some(topic) = &a.csv {
        if !topic.ends_with("/motion_frame") {
            bail!(
                "--csv {topic}: only the frame topic exports as CSV (here: {})",
                rec.counts
                    .keys()
                    .filter(|t| t.ends_with("/motion_frame"))
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        if !rec.counts.contains_key(topic) {
            bail!("--csv {topic}: no such topic in {name}");
        }
        let mut w = recordings::csv::CsvWriter::new(std::io::BufWriter::new(std::io::stdout()))?;
        for f in &rec.frames {
            w.write(f)?;
        }
        w.finish()?;
        return Ok(());
    }
    let meta = rec.metadata.get("launchsim");
    out!("{name}");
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
                out!("  {k}: {v}");
            }
        }
    } else {
        out!("  (no launchsim metadata: not a launchsim recording?)");
    }
    let (t0, t1) = match (rec.frames.first(), rec.frames.last()) {
        (Some(a), Some(b)) => (a.wall_time_ns, b.wall_time_ns),
        _ => (0, 0),
    };
    let secs = (t1 - t0).max(0) as f64 / 1e9;
    out!(
        "  duration {secs:.3} s, {} frames{}",
        rec.frames.len(),
        match (&rec.damage, rec.complete) {
            (Some(d), _) => format!(", ends early: {d} (launchsim recover makes it indexed)"),
            (None, false) => ", no footer (launchsim recover makes it indexed)".into(),
            _ => String::new(),
        }
    );
    out!("topics:");
    for (t, n) in &rec.counts {
        let rate = if secs > 0.0 { *n as f64 / secs } else { 0.0 };
        out!("  {t:<32} {n:>8} messages {rate:>9.1} /s");
    }
    let launches: Vec<u64> = rec
        .events
        .iter()
        .filter(|e| {
            e.kind as u32 == event_kind::APPLIED
                && matches!(
                    e.command_kind as u32,
                    command_kind::FIRE | command_kind::PROGRAM
                )
        })
        .map(|e| e.tick)
        .collect();
    out!("launches: {}", launches.len());
    for (i, &t) in launches.iter().enumerate() {
        let end = launches.get(i + 1).copied().unwrap_or(u64::MAX);
        let mut p = rt_core::summary::Peaks::default();
        for f in rec.frames.iter().filter(|f| f.tick >= t && f.tick < end) {
            p.note(f);
        }
        out!("  launch {} at tick {t}:", i + 1);
        for line in p.to_string().lines().skip(1) {
            out!("    {line}");
        }
    }
    let impacts: Vec<_> = rec
        .events
        .iter()
        .filter(|e| e.kind as u32 == event_kind::ROUND_IMPACT)
        .collect();
    if !impacts.is_empty() {
        out!(
            "round impacts: {} (deviation + = right of the aim)",
            impacts.len()
        );
        out!("  round tube  exit tick  range [m]  deviation [m]  flight [s]");
        for e in &impacts {
            out!(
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
    out!(
        "dropped ticks: {}",
        if dropped.is_empty() {
            "none".into()
        } else {
            dropped.join(", ")
        }
    );
    if let Some(end) = rec.metadata.get("launchsim.end") {
        out!("loop and recorder (end of run):");
        for (k, v) in end {
            out!("  {k}: {v}");
        }
    } else {
        out!("loop and recorder: no end-of-run metadata (the run did not end cleanly)");
    }
    Ok(())
}
