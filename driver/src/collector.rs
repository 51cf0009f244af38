//! What a run reports: the collector on the drain thread (peaks, events,
//! CSV), and the report it makes at the end.

use std::collections::VecDeque;
use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use bridges::drain::Consumer;
use recordings::csv::CsvWriter;
use rt_core::command::Event;
use rt_core::model::{MechanismKind, RoundImpact, StopKind};
use rt_core::summary::Peaks;
use rt_core::time::format_ns_as_s;
use rt_core::{LoopStats, MotionFrame};

use crate::error::{Error, Result};
use crate::plan::Plan;

/// Event lines the report keeps from the start of a run.
pub const NOTES_HEAD: usize = 1000;
/// Event lines the report keeps from the end of a run.
pub const NOTES_TAIL: usize = 1000;

/// The report's event lines: the first [`NOTES_HEAD`] and the last
/// [`NOTES_TAIL`]; those in between are counted. A driver runs all day, and
/// well-formed commands reach the executive at up to the intake's rate
/// limit, 1000 a second, each an event and a line of 30-120 bytes with its
/// allocation: kept whole, 30-120 KB/s for as long as a flood lasts (issue
/// 16). The recording and the event services carry every event.
#[derive(Debug, Default)]
pub struct Notes {
    head: Vec<String>,
    tail: VecDeque<String>,
    omitted: u64,
}

impl Notes {
    /// Adds a line; past the head, the oldest line of the tail goes.
    pub fn push(&mut self, line: String) {
        if self.head.len() < NOTES_HEAD {
            self.head.push(line);
            return;
        }
        if self.tail.len() == NOTES_TAIL {
            self.tail.pop_front();
            self.omitted += 1;
        }
        self.tail.push_back(line);
    }

    /// No line at all.
    pub fn is_empty(&self) -> bool {
        self.head.is_empty()
    }

    /// Lines dropped between the head and the tail.
    pub fn omitted(&self) -> u64 {
        self.omitted
    }

    /// The first lines (at most [`NOTES_HEAD`]).
    pub fn head(&self) -> &[String] {
        &self.head
    }

    /// The last lines (after [`Self::omitted`] others).
    pub fn tail(&self) -> impl Iterator<Item = &String> {
        self.tail.iter()
    }
}

/// Rounds the report lists (as many as the control thread keeps impacts
/// of, `bridges::control`); later ones are counted.
pub const MAX_LISTED_ROUNDS: usize = 10_000;

/// Collects what the drain thread sees.
pub struct Collector {
    /// Peaks of the run's motion.
    pub peaks: Peaks,
    csv: Option<CsvWriter<BufWriter<File>>>,
    csv_error: Option<std::io::Error>,
    /// One line per event worth reporting (bounded: [`Notes`]).
    pub notes: Notes,
    dt_ns: u64,
    /// Rounds that left their tube, with their tick: the first
    /// [`MAX_LISTED_ROUNDS`] (~120 B each, for the report's table).
    pub rounds: Vec<(u64, rt_core::model::RoundExit)>,
    /// Every round that left its tube.
    pub rounds_total: u64,
    /// An automatic weapon's bolt: each closing's round and cycle, for the
    /// first [`MAX_LISTED_ROUNDS`] rounds.
    pub closings: Vec<(u32, f64)>,
    /// The bolt's steps counted: closings, rounds fed, rear-stop strikes.
    pub bolt: BoltCounts,
    /// Whether the motion settled after the last launch.
    pub settling: rt_core::settle::Settling,
}

/// An automatic weapon's bolt over a run ([`Collector::bolt`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BoltCounts {
    /// Times it closed.
    pub closed: u64,
    /// Rounds it fed.
    pub fed: u64,
    /// Times it struck the rear stop.
    pub rear_strikes: u64,
    /// The fastest of those strikes, m/s.
    pub rear_fastest_m_s: f64,
}

impl Collector {
    /// A collector for ticks of `dt_ns`, writing every frame to `csv` if given.
    pub fn new(csv: Option<&Path>, dt_ns: u64) -> Result<Self> {
        let csv = match csv {
            None => None,
            Some(p) => Some(
                File::create(p)
                    .and_then(|f| CsvWriter::new(BufWriter::new(f)))
                    .map_err(Error::io(format!("--csv {}", p.display())))?,
            ),
        };
        Ok(Self {
            peaks: Peaks::default(),
            csv,
            csv_error: None,
            notes: Notes::default(),
            dt_ns,
            rounds: Vec::new(),
            rounds_total: 0,
            closings: Vec::new(),
            bolt: BoltCounts::default(),
            settling: rt_core::settle::Settling::new(dt_ns),
        })
    }
}

impl Consumer for Collector {
    fn frame(&mut self, f: &MotionFrame) {
        self.peaks.note(f);
        self.settling.note(f);
        if let (Some(w), None) = (self.csv.as_mut(), self.csv_error.as_ref())
            && let Err(e) = w.write(f)
        {
            self.csv_error = Some(e);
        }
    }

    fn event(&mut self, e: &Event) {
        let t = |tick: u64| format_ns_as_s(tick * self.dt_ns);
        match *e {
            // Scheduling is acknowledged to the sender; the report lists what happened.
            Event::Accepted { .. } => {}
            Event::Applied(s) => {
                let what = match s.kind {
                    rt_core::CommandKind::SetIsolation(i) => i.to_string(),
                    rt_core::CommandKind::Output(o) => o.to_string(),
                    k => k.to_string(),
                };
                self.notes
                    .push(format!("{} {what} (tick {})", t(s.tick), s.tick))
            }
            Event::Rejected {
                tick,
                command,
                reason,
            } => self.notes.push(match command.kind {
                rt_core::CommandKind::Output(o) => {
                    format!("{} rejected {o}: {reason}", t(tick))
                }
                k => format!("{} rejected {k} #{}: {reason}", t(tick), command.id),
            }),
            Event::Cancelled { tick, command } => self.notes.push(format!(
                "{} cancelled {} #{}",
                t(tick),
                command.kind,
                command.id
            )),
            Event::Fault { tick, kind } => self
                .notes
                .push(format!("{} FAULT {kind:?}: model reset to rest", t(tick))),
            Event::Dropped { first, count } => self.notes.push(format!(
                "{} dropped {count} tick(s) from tick {first}",
                t(first)
            )),
            Event::RoundExit { tick, exit } => {
                self.notes.push(format!(
                    "{} round {} left tube {} (tick {tick})",
                    t(tick),
                    exit.round,
                    exit.tube
                ));
                self.rounds_total += 1;
                if self.rounds.len() < MAX_LISTED_ROUNDS {
                    self.rounds.push((tick, exit));
                }
            }
            Event::Stoppage { tick, stoppage } => self.notes.push(format!(
                "{} STOPPAGE with round {}: {}; the burst ended (reset to clear)",
                format_ns_as_s(tick * self.dt_ns + stoppage.offset_ns),
                stoppage.round,
                stoppage.kind
            )),
            // The bolt's rear stop is part of its cycle: counted for the
            // rounds table, not a line each.
            Event::StopStruck { strike, .. } if strike.stop == StopKind::BoltRear => {
                self.bolt.rear_strikes += 1;
                self.bolt.rear_fastest_m_s = self.bolt.rear_fastest_m_s.max(strike.speed_m_s);
            }
            Event::Mechanism { mechanism: m, .. } => match m.kind {
                MechanismKind::BoltClosed => {
                    self.bolt.closed += 1;
                    if self.closings.len() < MAX_LISTED_ROUNDS {
                        self.closings.push((m.round, m.cycle_s));
                    }
                }
                MechanismKind::RoundFed => self.bolt.fed += 1,
            },
            Event::StopStruck { tick, strike } => self.notes.push(format!(
                "{} END STOP struck: {} at {:.3} m/s",
                format_ns_as_s(tick * self.dt_ns + strike.offset_ns),
                strike.stop,
                strike.speed_m_s
            )),
            Event::Parked { tick, report } => self.notes.push(format!(
                "{} platform parked: {} took {} (bound {})",
                t(tick),
                report.cause.name(),
                format_ns_as_s(report.ticks * self.dt_ns),
                format_ns_as_s(report.bound_ticks * self.dt_ns)
            )),
        }
    }
}

/// The impacts of a run's rounds: those the flight thread flew
/// (`flown`), or — offline, where there is none — the collector's rounds
/// flown now with the profile's flight model. A model without a flight
/// model (the AGS-17's grenades) gets the gun's table, paced or offline.
fn write_impacts(
    out: &mut String,
    plan: &Plan,
    c: &Collector,
    flown: Option<&[(u64, RoundImpact)]>,
) {
    let computed: Vec<(u64, RoundImpact)>;
    let Some(fly) = motion_profiles::flight_of(&plan.profile) else {
        return write_gun_rounds(out, plan, c);
    };
    let fly = Some(fly).filter(|_| plan.flights);
    let impacts = match (flown, fly) {
        (Some(f), _) => f,
        (None, Some(fly)) => {
            computed = c.rounds.iter().map(|(t, e)| (*t, fly(e))).collect();
            &computed
        }
        (None, None) => return,
    };
    if c.rounds.is_empty() && impacts.is_empty() {
        return;
    }
    line!(
        out,
        "rounds ({} left their tubes, {} flown; deviation + = right of the aim):",
        c.rounds_total,
        impacts.len()
    );
    line!(
        out,
        "  round tube   exit [s]  elev [°]  trav [°]  range [m]  deviation [m]  flight [s]"
    );
    for (tick, i) in impacts {
        let e = &i.exit;
        line!(
            out,
            "  {:>5} {:>4} {:>10.4} {:>9.3} {:>9.3} {:>10.1} {:>14.2} {:>11.2}",
            e.round,
            e.tube,
            (tick * plan.dt_ns + e.offset_ns) as f64 * 1e-9,
            e.elevation_rad.to_degrees(),
            e.traverse_rad.to_degrees(),
            i.range_m,
            i.deviation_m,
            i.time_of_flight_s
        );
    }
    write_unlisted(out, c);
}

/// The line saying how many rounds the table leaves out, if any.
fn write_unlisted(out: &mut String, c: &Collector) {
    let listed = c.rounds.len() as u64;
    if c.rounds_total > listed {
        line!(
            out,
            "  … {} more rounds not listed here (the first {MAX_LISTED_ROUNDS} are)",
            c.rounds_total - listed
        );
    }
}

/// The rounds table of a gun whose rounds have a chamber (AGS-17): each
/// round's ignition, peak pressure, muzzle velocity, time in the bore, its
/// cycle (ignition to the next ignition; for the last round, to the
/// moment its closed bolt would let the next one fire: the model's
/// closing) and the barrel's bounce at exit (the angles from the laying,
/// vertical + = muzzle up, horizontal + = right); then the bolt's count.
pub fn write_gun_rounds(out: &mut String, plan: &Plan, c: &Collector) {
    let gun: Vec<_> = c
        .rounds
        .iter()
        .filter(|(_, e)| e.peak_pressure_pa > 0.0)
        .collect();
    if gun.is_empty() {
        return;
    }
    let ignition = |(tick, e): &(u64, rt_core::model::RoundExit)| {
        (tick * plan.dt_ns + e.offset_ns) as f64 * 1e-9 - e.time_in_bore_s
    };
    let unlisted = c.rounds_total - c.rounds.len() as u64;
    line!(out, "rounds ({} fired):", gun.len() as u64 + unlisted);
    line!(
        out,
        "  round  ignition [s]  peak [MPa]  muzzle [m/s]  in bore [ms]  cycle [s]  bounce v [mrad]  bounce h [mrad]"
    );
    for (i, r) in gun.iter().enumerate() {
        let e = &r.1;
        let closing = c
            .closings
            .iter()
            .find(|(round, _)| *round == e.round)
            .map(|(_, cycle)| *cycle);
        let cycle = match (gun.get(i + 1), closing) {
            (Some(n), _) => format!("{:.4}", ignition(n) - ignition(r)),
            (None, Some(cycle)) => format!("{cycle:.4}"),
            // Still open at the run's end.
            (None, None) => "open".to_string(),
        };
        line!(
            out,
            "  {:>5} {:>13.4} {:>11.2} {:>13.2} {:>13.3} {:>10} {:>16.3} {:>16.3}",
            e.round,
            ignition(r),
            e.peak_pressure_pa / 1e6,
            e.muzzle_velocity_m_s,
            e.time_in_bore_s * 1e3,
            cycle,
            (e.elevation_rad - e.laid_elevation_rad) * 1e3,
            (e.traverse_rad - e.laid_traverse_rad) * 1e3
        );
    }
    write_unlisted(out, c);
    let b = &c.bolt;
    let n = |n: u64, what: &str| format!("{n} {what}{}", if n == 1 { "" } else { "s" });
    line!(
        out,
        "  bolt: {}, {} fed, {}{}",
        n(b.closed, "closing"),
        n(b.fed, "round"),
        n(b.rear_strikes, "rear-stop strike"),
        if b.rear_strikes > 0 {
            format!(" (fastest at {:.2} m/s)", b.rear_fastest_m_s)
        } else {
            String::new()
        }
    );
}

/// The summary's settling line (none without a launch): when the motion
/// fell into the band after the last launch, or that it did not, and why
/// (the linearised model's modes, [`rt_core::settle::explain`]).
fn write_settling(out: &mut String, plan: &Plan, s: &rt_core::settle::Settling) {
    use rt_core::settle::{BAND, SIGNALS, Verdict};
    match s.verdict() {
        None => {}
        Some(Verdict::Settled { after_s }) => line!(
            out,
            "settling: inside {:.0} % of its peaks {after_s:.3} s after the last launch",
            BAND * 100.0
        ),
        Some(Verdict::NotSettled {
            signal,
            share,
            left_s,
        }) => {
            let why = motion_profiles::linearised(&plan.profile)
                .ok()
                .and_then(|l| rt_core::modal::modes(&l).ok())
                .map_or_else(
                    || "the model's modes could not be computed".to_string(),
                    |m| rt_core::settle::explain(&m, left_s).to_string(),
                );
            line!(
                out,
                "settling: NOT settled at the end: {} is still at {:.0} % of its peak {left_s:.3} s after the last launch; why: {why}",
                SIGNALS[signal],
                share * 100.0
            );
        }
    }
}

/// The run's report (profile, events, impacts, peaks, loop statistics),
/// after closing the CSV file, and the error writing the CSV met, if any
/// (the report is printed either way).
pub fn finish_report(
    plan: &Plan,
    mut c: Collector,
    stats: &LoopStats,
    flown: Option<&[(u64, RoundImpact)]>,
) -> (String, Option<Error>) {
    let mut out = String::new();
    line!(
        out,
        "profile {} (model {}), dt {} ns, {} ticks ({})",
        plan.profile.source,
        plan.profile.model_name(),
        plan.dt_ns,
        plan.ticks,
        format_ns_as_s(plan.ticks * plan.dt_ns)
    );
    line!(out, "events:");
    if c.notes.is_empty() {
        line!(out, "  (none)");
    }
    for n in c.notes.head() {
        line!(out, "  {n}");
    }
    if c.notes.omitted() > 0 {
        line!(
            out,
            "  … {} more events not listed here (the first {NOTES_HEAD} and the last {NOTES_TAIL} are)",
            c.notes.omitted()
        );
    }
    for n in c.notes.tail() {
        line!(out, "  {n}");
    }
    write_impacts(&mut out, plan, &c, flown);
    let _ = write!(out, "{}", c.peaks);
    write_settling(&mut out, plan, &c.settling);
    line!(out, "loop:");
    for line in stats.to_string().lines() {
        line!(out, "  {line}");
    }
    if let Some(e) = c.csv_error.take() {
        return (
            out,
            Some(Error::Io {
                what: "writing CSV".into(),
                source: e,
            }),
        );
    }
    let flushed = c.csv.take().map(|w| w.finish());
    (
        out,
        flushed.and_then(|r| r.err()).map(|source| Error::Io {
            what: "flushing CSV".into(),
            source,
        }),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn notes_keep_their_head_and_tail_and_count_the_rest() {
        let mut n = Notes::default();
        assert!(n.is_empty());
        let total = NOTES_HEAD + NOTES_TAIL + 123;
        for k in 0..total {
            n.push(format!("line {k}"));
        }
        assert_eq!(n.omitted(), 123);
        assert_eq!(n.head().len(), NOTES_HEAD);
        assert_eq!(n.head()[0], "line 0");
        assert_eq!(n.head()[NOTES_HEAD - 1], format!("line {}", NOTES_HEAD - 1));
        let tail: Vec<_> = n.tail().collect();
        assert_eq!(tail.len(), NOTES_TAIL);
        assert_eq!(*tail[0], format!("line {}", NOTES_HEAD + 123));
        assert_eq!(*tail[NOTES_TAIL - 1], format!("line {}", total - 1));
    }

    #[test]
    fn rounds_past_the_listed_ones_are_counted_not_kept() {
        let mut c = Collector::new(None, 1_000_000).expect("collector");
        let exit = rt_core::model::RoundExit {
            round: 0,
            tube: 0,
            offset_ns: 0,
            laid_elevation_rad: 0.0,
            laid_traverse_rad: 0.0,
            elevation_rad: 0.0,
            traverse_rad: 0.0,
            pitch_rate_rad_s: 0.0,
            yaw_rate_rad_s: 0.0,
            tip_velocity_m_s: [0.0; 3],
            height_m: 0.0,
            muzzle_velocity_m_s: 0.0,
            peak_pressure_pa: 0.0,
            time_in_bore_s: 0.0,
        };
        for k in 0..MAX_LISTED_ROUNDS as u64 + 7 {
            c.event(&Event::RoundExit { tick: k, exit });
        }
        assert_eq!(c.rounds.len(), MAX_LISTED_ROUNDS);
        assert_eq!(c.rounds_total, MAX_LISTED_ROUNDS as u64 + 7);
        let mut out = String::new();
        write_unlisted(&mut out, &c);
        assert!(out.contains("… 7 more rounds not listed here"), "{out}");
    }

    #[test]
    fn a_short_run_keeps_every_line() {
        let mut n = Notes::default();
        for k in 0..10 {
            n.push(format!("line {k}"));
        }
        assert_eq!((n.omitted(), n.head().len(), n.tail().count()), (0, 10, 0));
    }
}
