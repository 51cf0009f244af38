//! `launchsim resim`: a recording re-simulated offline from its attached
//! profiles and its commands as they took effect, compared bit for bit.

use bridges::wire::event_kind;
use motion_profiles::ModelVisitor;
use recordings::reader::Recording;
use rt_core::command::{CommandKind, Event, Handoff, StampedCommand};
use rt_core::executive::{Executive, RunLog};
use rt_core::model::RoundExit;
use rt_core::{Model, MotionFrame};

use crate::error::{Error, Result, invalid};
use crate::plan::cueing;
use crate::progress::Progress;

/// The run log of a recording: the commands as they took effect, in order,
/// and the dropped tick ranges, from its event stream.
pub fn run_log(events: &[bridges::ros::msgs::LaunchEvent]) -> Result<RunLog> {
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
                    // The setting travels in the event (wire.rs,
                    // `command_kind::SET_ISOLATION`).
                    None if e.command_kind as u32 == bridges::wire::command_kind::SET_ISOLATION => {
                        CommandKind::SetIsolation(bridges::wire::isolation_of_event(
                            e.count,
                            e.shot == 1,
                            [e.elevation_rad, e.traverse_rad, e.range_m, e.deviation_m],
                        ))
                    }
                    // An output's report (wire.rs, `command_kind::OUTPUT`).
                    None if e.command_kind as u32 == bridges::wire::command_kind::OUTPUT => {
                        match bridges::wire::output_of_event(e.count, e.shot)
                            .filter(|o| (o.output as usize) < rt_core::cueing::MAX_OUTPUTS)
                        {
                            Some(o) => CommandKind::Output(o),
                            None => invalid!(
                                "the output report applied at tick {} (event {}: output {}, code {:#x}) is not one this build knows",
                                e.tick,
                                e.seq,
                                e.count,
                                e.shot
                            ),
                        }
                    }
                    k => k.unwrap_or(CommandKind::Fire),
                },
                id: log.commands.len() as u64 + 1,
            }),
            event_kind::DROPPED => log.drops.push((e.tick, e.count)),
            _ => {}
        }
    }
    Ok(log)
}

struct Resim<'a> {
    progress: Progress<'a>,
    last_tick: u64,
    /// Frames before this tick are simulated, not kept (a later part of a
    /// split recording compares its own frames only).
    keep_from: u64,
    log: RunLog,
    cueing: rt_core::cueing::Cueing,
}

/// A re-simulation's frames and the rounds that left their tubes.
type Resimulated = (Vec<MotionFrame>, Vec<(u64, RoundExit)>);

impl ModelVisitor for Resim<'_> {
    type Output = Result<Resimulated>;
    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let events = Handoff::new(1 << 16);
        let mut exec = Executive::new(model, self.last_tick, None, events.clone())
            .with_platform(self.cueing)?;
        // Frames and events, taken as they come (the event handoff is bounded).
        struct Sink<'a> {
            frames: Vec<MotionFrame>,
            keep_from: u64,
            exits: Vec<(u64, RoundExit)>,
            events: &'a Handoff<Event>,
            progress: Progress<'a>,
            ticks: u64,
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
                if f.tick >= self.keep_from {
                    self.frames.push(*f);
                }
                if f.tick % 4096 == 0 {
                    (self.progress)(f.tick + 1, self.ticks);
                }
                true
            }
        }
        let mut sink = Sink {
            frames: Vec::new(),
            keep_from: self.keep_from,
            exits: Vec::new(),
            events: &events,
            progress: self.progress,
            ticks: self.last_tick + 1,
        };
        exec.replay_log(&self.log, 0, &mut sink);
        sink.take_events();
        (self.progress)(self.last_tick + 1, self.last_tick + 1);
        Ok((sink.frames, sink.exits))
    }
}

/// The recorded events of one kind.
fn of_kind(
    events: &[bridges::ros::msgs::LaunchEvent],
    kind: u32,
) -> Vec<&bridges::ros::msgs::LaunchEvent> {
    events.iter().filter(|e| e.kind as u32 == kind).collect()
}

/// The items a recording's OVERFLOW events count as lost.
fn lost_items(events: &[bridges::ros::msgs::LaunchEvent]) -> u64 {
    of_kind(events, event_kind::OVERFLOW)
        .iter()
        .map(|e| e.count)
        .sum()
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
    let recorded = of_kind(events, event_kind::ROUND_IMPACT);
    // A complete recording of a run that flew its rounds holds every
    // impact, less the items its OVERFLOW events say were lost (an exit or
    // an impact among them), and never one twice.
    let lost = lost_items(events);
    if complete && flights && (recorded.len() as u64).saturating_add(lost) < exits.len() as u64 {
        return Err(Error::Differs(format!(
            "resim: {} rounds left their tubes in the re-simulation but the recording has {} impacts and counts {lost} items lost",
            exits.len(),
            recorded.len()
        )));
    }
    let mut seen = std::collections::BTreeSet::new();
    if let Some(e) = recorded.iter().find(|e| !seen.insert((e.tick, e.shot))) {
        return Err(Error::Differs(format!(
            "resim: round {} (exit tick {}) has two impacts in the recording",
            e.shot, e.tick
        )));
    }
    if recorded.is_empty() {
        return Ok(0);
    }
    let fly = motion_profiles::flight_of(profile).ok_or_else(|| {
        Error::Invalid(format!(
            "{name}: round impacts recorded, but the profile's model has no flight model"
        ))
    })?;
    let differ = Error::Differs;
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

/// Compares the recorded `ROUND_EXIT` events with the re-simulated exits,
/// bit for bit in every field the record carries; a complete recording
/// must hold every re-simulated exit. Gives how many were compared.
fn compare_exits(
    events: &[bridges::ros::msgs::LaunchEvent],
    exits: &[(u64, RoundExit)],
    complete: bool,
) -> Result<usize> {
    let recorded = of_kind(events, event_kind::ROUND_EXIT);
    let lost = lost_items(events);
    if complete && (recorded.len() as u64).saturating_add(lost) < exits.len() as u64 {
        return Err(Error::Differs(format!(
            "resim: {} rounds left in the re-simulation but the recording has {} exits and counts {lost} items lost",
            exits.len(),
            recorded.len()
        )));
    }
    for e in &recorded {
        let Some((_, exit)) = exits
            .iter()
            .find(|(t, x)| *t == e.tick && x.round == e.shot)
        else {
            return Err(Error::Differs(format!(
                "resim: round {} (exit tick {}) is recorded but did not leave in the re-simulation",
                e.shot, e.tick
            )));
        };
        let pairs = [
            ("tube", e.tube as f64, exit.tube as f64),
            (
                "offset_ns",
                e.offset_ns as f64,
                exit.offset_ns.min(u32::MAX as u64) as f64,
            ),
            ("elevation_rad", e.elevation_rad, exit.elevation_rad),
            ("traverse_rad", e.traverse_rad, exit.traverse_rad),
            (
                "muzzle_velocity_m_s",
                e.muzzle_velocity_m_s,
                exit.muzzle_velocity_m_s,
            ),
            (
                "peak_pressure_pa",
                e.peak_pressure_pa,
                exit.peak_pressure_pa,
            ),
            ("time_in_bore_s", e.time_in_bore_s, exit.time_in_bore_s),
        ];
        if let Some((k, a, b)) = pairs.iter().find(|(_, a, b)| a.to_bits() != b.to_bits()) {
            return Err(Error::Differs(format!(
                "resim: round {} (exit tick {}) differs: {k} {a} recorded vs {b} re-simulated",
                e.shot, e.tick
            )));
        }
    }
    Ok(recorded.len())
}

/// A part after the first of a split recording (metadata `part` > 1), with
/// the events of the parts before it (read from the same directory; their
/// frames are not kept): a re-simulation starts at the run's first tick and
/// needs every command since. Any other recording comes back unchanged.
pub fn with_earlier_parts(path: &std::path::Path, mut rec: Recording) -> Result<Recording> {
    let meta = rec.metadata.get("launchsim");
    let part: u32 = match meta.and_then(|m| m.get("part")) {
        None => return Ok(rec),
        Some(p) => p
            .parse()
            .map_err(|e| Error::Invalid(format!("{}: metadata `part` {p}: {e}", path.display())))?,
    };
    if part <= 1 {
        return Ok(rec);
    }
    let run = meta.and_then(|m| m.get("run")).ok_or_else(|| {
        Error::Invalid(format!(
            "{}: part {part} without metadata `run`",
            path.display()
        ))
    })?;
    let first = path.with_file_name(run);
    let mut events = Vec::new();
    for k in 1..part {
        let p = recordings::recorder::part_path(&first, k);
        let earlier = recordings::reader::read_file(&p).map_err(|e| {
            Error::Invalid(format!(
                "{} is part {part} of a split recording: re-simulating it needs part {k}, {}: {e}",
                path.display(),
                p.display()
            ))
        })?;
        events.extend(earlier.events);
    }
    events.append(&mut rec.events);
    rec.events = events;
    Ok(rec)
}

/// A part before the last of a split recording, with the impacts of its
/// rounds that the parts after it hold (a round that leaves near a part's
/// end lands, off the loop, after the recorder has moved on; the impact
/// is filed where it arrives). Only impacts of rounds that left within
/// this part's frames are taken; any other recording comes back unchanged.
pub fn with_later_impacts(path: &std::path::Path, mut rec: Recording) -> Result<Recording> {
    let meta = rec.metadata.get("launchsim");
    let part: u32 = meta
        .and_then(|m| m.get("part"))
        .and_then(|p| p.parse().ok())
        .unwrap_or(1);
    let first = match meta.and_then(|m| m.get("run")) {
        Some(run) if part > 1 => path.with_file_name(run),
        _ => path.to_path_buf(),
    };
    let Some(last) = rec.frames.last().map(|f| f.tick) else {
        return Ok(rec);
    };
    for k in part + 1.. {
        let p = recordings::recorder::part_path(&first, k);
        if !p.exists() {
            break;
        }
        let later = recordings::reader::read_file(&p).map_err(|e| {
            Error::Invalid(format!(
                "{} continues in {}, which holds its late impacts: {e}",
                path.display(),
                p.display()
            ))
        })?;
        rec.events.extend(
            later
                .events
                .into_iter()
                .filter(|e| e.kind as u32 == event_kind::ROUND_IMPACT && e.tick <= last),
        );
    }
    Ok(rec)
}

/// Re-simulates the recording `rec` (read from `name`) offline from its
/// attached profiles and its commands as they took effect, and compares
/// every recorded frame, and every recorded impact flown again, bit for
/// bit. Gives the summary line; [`Error::Differs`] names the first
/// difference. `progress` hears (ticks re-simulated, ticks in all).
pub fn resim(name: &str, rec: &Recording, progress: Progress<'_>) -> Result<String> {
    let meta = rec.metadata.get("launchsim").ok_or_else(|| {
        Error::Invalid(format!(
            "{name}: not a launchsim recording (no `launchsim` metadata)"
        ))
    })?;
    let num = |k: &str| -> Result<u64> {
        let v = meta
            .get(k)
            .ok_or_else(|| Error::Invalid(format!("{name}: metadata `{k}` missing")))?;
        v.parse()
            .map_err(|e| Error::Invalid(format!("{name}: metadata `{k}`: {e}")))
    };
    let (dt_ns, ticks) = (num("dt_ns")?, num("ticks")?);
    if ticks == 0 {
        invalid!("{name}: metadata `ticks` is 0");
    }
    let attachment = |file: &str| {
        rec.attachments
            .iter()
            .find(|(n, _)| n == file)
            .map(|(_, d)| String::from_utf8_lossy(d).into_owned())
            .ok_or_else(|| Error::Invalid(format!("{name}: the attachment {file} is missing")))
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
            Some(d) => invalid!("{name}: no frames before the file is damaged: {d}"),
            None => invalid!("{name}: no frames recorded"),
        }
    }
    let log = run_log(&rec.events)?;
    let job = Resim {
        progress,
        // To the last recorded frame: a run stopped by a signal ran on until
        // its platform parked, beyond the planned ticks
        // (rt_core::pacing::run_paced); a part of a split run, or a file cut
        // short, ends before them. Commands after it change no recorded frame.
        last_tick: rec.frames.last().map_or(ticks - 1, |f| f.tick),
        keep_from: rec.frames.first().map_or(0, |f| f.tick),
        log: log.clone(),
        cueing: cueing(&platform, dt_ns)?,
    };
    let (want, exits) = motion_profiles::build(&profile, dt_ns, job)??;
    let mut w = want.iter().peekable();
    for (i, got) in rec.frames.iter().enumerate() {
        while w.next_if(|f| f.tick < got.tick).is_some() {}
        let Some(exp) = w.next() else {
            return Err(Error::Differs(format!(
                "resim: recorded frame {i} has tick {} beyond the re-simulation's last",
                got.tick
            )));
        };
        if let Some(d) = got.first_difference(exp) {
            return Err(Error::Differs(format!(
                "resim: tick {} (frame {i}) differs: {d} (recorded vs re-simulated)",
                got.tick
            )));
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
    // A model without a flight model (MFU, AGS-17) has exits only.
    let flights = meta.get("flights").is_none_or(|v| v != "off")
        && motion_profiles::flight_of(&profile).is_some();
    let impacts = compare_impacts(name, &profile, &rec.events, &exits, complete, flights)?;
    let exits_compared = compare_exits(&rec.events, &exits, complete)?;
    let first = rec.frames[0].tick;
    let last = rec.frames[rec.frames.len() - 1].tick;
    Ok(format!(
        "resim: {} recorded frames (ticks {first} to {last}){} identical to the re-simulation; {} commands, {} dropped ranges replayed{}",
        rec.frames.len(),
        match (exits_compared, impacts) {
            (0, 0) => String::new(),
            (n, 0) => format!(" and {n} round exits"),
            (_, n) => format!(" and {n} round impacts"),
        },
        log.commands.len(),
        log.drops.len(),
        match (&rec.damage, rec.complete) {
            (Some(d), _) => format!("; the recording ends early: {d}"),
            (None, false) => "; the recording has no footer (not closed)".into(),
            _ => String::new(),
        }
    ))
}
