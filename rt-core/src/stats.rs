//! Loop statistics: fixed-size log-linear histograms (no allocation after
//! construction) for wake-up latency and tick compute time, plus counters.

use std::fmt;

const SUB_BITS: u32 = 6;
const SUB: usize = 1 << SUB_BITS; // 64 sub-buckets per octave: ≤ 1.6 % bucket width
const BUCKETS: usize = SUB + (64 - SUB_BITS as usize) * SUB;

/// Histogram of nanosecond values. Values below 64 ns are exact; above, each
/// power of two is split into 64 buckets (relative resolution better than
/// 1.6 %). Percentiles report the upper edge of their bucket; `max` is exact.
#[derive(Clone)]
pub struct Histogram {
    counts: Box<[u64; BUCKETS]>,
    total: u64,
    max: u64,
    sum: u128,
}

impl Default for Histogram {
    fn default() -> Self {
        Self::new()
    }
}

impl fmt::Debug for Histogram {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "Histogram({})", self.summary())
    }
}

fn index_of(v: u64) -> usize {
    if v < SUB as u64 {
        v as usize
    } else {
        let e = 63 - v.leading_zeros(); // ≥ SUB_BITS
        let m = (v >> (e - SUB_BITS)) as usize; // in [SUB, 2·SUB)
        SUB + (e - SUB_BITS) as usize * SUB + (m - SUB)
    }
}

fn upper_edge(i: usize) -> u64 {
    if i < SUB {
        i as u64
    } else {
        let e = ((i - SUB) / SUB) as u32 + SUB_BITS;
        let m = ((i - SUB) % SUB + SUB) as u64;
        // Bucket covers [m << s, (m + 1) << s) with s = e − SUB_BITS.
        ((((m + 1) as u128) << (e - SUB_BITS)) - 1).min(u64::MAX as u128) as u64
    }
}

impl Histogram {
    /// An empty histogram (allocates its buckets once, here).
    pub fn new() -> Self {
        Self {
            counts: Box::new([0; BUCKETS]),
            total: 0,
            max: 0,
            sum: 0,
        }
    }

    /// Records one value, ns. Does not allocate.
    #[inline]
    pub fn record(&mut self, v: u64) {
        self.counts[index_of(v)] += 1;
        self.total += 1;
        self.sum += v as u128;
        if v > self.max {
            self.max = v;
        }
    }

    /// Number of recorded values.
    pub fn count(&self) -> u64 {
        self.total
    }

    /// Largest recorded value, ns (exact).
    pub fn max(&self) -> u64 {
        self.max
    }

    /// Mean, ns.
    pub fn mean(&self) -> f64 {
        if self.total == 0 {
            0.0
        } else {
            self.sum as f64 / self.total as f64
        }
    }

    /// The value at quantile `q` in [0, 1], ns: the upper edge of the bucket
    /// holding the ⌈q·n⌉-th smallest value, capped at the exact maximum.
    pub fn quantile(&self, q: f64) -> u64 {
        if self.total == 0 {
            return 0;
        }
        let rank = ((q.clamp(0.0, 1.0) * self.total as f64).ceil() as u64).max(1);
        let mut seen = 0;
        for (i, c) in self.counts.iter().enumerate() {
            seen += c;
            if seen >= rank {
                return upper_edge(i).min(self.max);
            }
        }
        self.max
    }

    /// Several quantiles (ascending `qs`) in one pass over the buckets; no allocation.
    pub fn quantiles<const N: usize>(&self, qs: [f64; N]) -> [u64; N] {
        let mut out = [0; N];
        if self.total == 0 {
            return out;
        }
        let ranks = qs.map(|q| ((q.clamp(0.0, 1.0) * self.total as f64).ceil() as u64).max(1));
        let mut j = 0;
        let mut seen = 0;
        for (i, c) in self.counts.iter().enumerate() {
            seen += c;
            while j < N && seen >= ranks[j] {
                out[j] = upper_edge(i).min(self.max);
                j += 1;
            }
            if j == N {
                break;
            }
        }
        for o in out.iter_mut().skip(j) {
            *o = self.max;
        }
        out
    }

    /// Adds another histogram's counts into this one.
    pub fn merge(&mut self, other: &Histogram) {
        for (a, b) in self.counts.iter_mut().zip(other.counts.iter()) {
            *a += b;
        }
        self.total += other.total;
        self.sum += other.sum;
        self.max = self.max.max(other.max);
    }

    /// `RESULT name p50=… p99=… p99.9=… max=…` in µs with `decimals`
    /// decimals: the line the benchmark scripts parse.
    pub fn result_us(&self, name: &str, decimals: usize) -> String {
        let [p50, p99, p999] = self.quantiles([0.5, 0.99, 0.999]);
        let us = |v: u64| v as f64 / 1e3;
        format!(
            "RESULT {name} p50={:.d$} p99={:.d$} p99.9={:.d$} max={:.d$}",
            us(p50),
            us(p99),
            us(p999),
            us(self.max),
            d = decimals
        )
    }

    /// `p50 … p99 … p99.9 … max` in µs, or "not measured" without samples.
    pub fn summary(&self) -> String {
        if self.total == 0 {
            // An offline run has no clock to measure against (and a paced
            // one whose every tick was late has no wake-up on time): say
            // so rather than print a distribution of nothing as zeros.
            return "not measured (no samples)".to_string();
        }
        format!(
            "n={} p50={:.1}µs p99={:.1}µs p99.9={:.1}µs max={:.1}µs",
            self.total,
            self.quantile(0.50) as f64 / 1e3,
            self.quantile(0.99) as f64 / 1e3,
            self.quantile(0.999) as f64 / 1e3,
            self.max as f64 / 1e3
        )
    }
}

/// Statistics of one run of the executive.
#[derive(Clone, Debug, Default)]
pub struct LoopStats {
    /// Start minus release time of every tick that started before its deadline, ns
    /// (late catch-up ticks are counted in `late`, not here).
    pub wake_latency_ns: Histogram,
    /// Compute time of each tick (commands, model step, publish), ns.
    pub compute_ns: Histogram,
    /// Ticks executed.
    pub ticks: u64,
    /// Ticks that started after their deadline (run back to back in catch-up).
    pub late: u64,
    /// Ticks that finished after their deadline.
    pub overruns: u64,
    /// Ticks never executed (skip policy, or catch-up past its limit).
    pub dropped: u64,
    /// Frames the sink could not take (handoff full).
    pub sink_overflows: u64,
    /// Events the event handoff could not take.
    pub event_overflows: u64,
    /// Commands rejected.
    pub rejected_commands: u64,
    /// Non-finite model values caught.
    pub faults: u64,
}

/// A small copyable snapshot of [`LoopStats`], published by the loop thread
/// about once a second for live diagnostics (`/diagnostics`, events).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LiveStats {
    /// The next tick to execute when the snapshot was taken.
    pub next_tick: u64,
    /// Ticks executed.
    pub ticks: u64,
    /// Late ticks.
    pub late: u64,
    /// Overruns.
    pub overruns: u64,
    /// Dropped ticks.
    pub dropped: u64,
    /// Frames the sinks could not take.
    pub sink_overflows: u64,
    /// Events the event handoff could not take.
    pub event_overflows: u64,
    /// Commands rejected by the executive.
    pub rejected_commands: u64,
    /// Faults caught.
    pub faults: u64,
    /// Wake-up latency p50, p99, p99.9 and max over the run so far, ns.
    pub wake_ns: [u64; 4],
    /// Tick compute time p50, p99, p99.9 and max over the run so far, ns.
    pub compute_ns: [u64; 4],
    /// The motion platform, if the run has one.
    pub platform: Option<PlatformLive>,
}

/// The platform part of [`LiveStats`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PlatformLive {
    /// [`crate::cueing::PlatformState`] as its number.
    pub state: u32,
    /// Counters of the cueing stage.
    pub stats: crate::cueing::CueingStats,
    /// The profile's bound from a park command to parked, ns.
    pub park_bound_ns: u64,
    /// The profile's bound from an e-stop to parked, ns.
    pub estop_bound_ns: u64,
}

impl LoopStats {
    /// The snapshot; one pass over each histogram, no allocation.
    pub fn live(&self, next_tick: u64) -> LiveStats {
        let q = |h: &Histogram| {
            let [a, b, c] = h.quantiles([0.5, 0.99, 0.999]);
            [a, b, c, h.max()]
        };
        LiveStats {
            next_tick,
            ticks: self.ticks,
            late: self.late,
            overruns: self.overruns,
            dropped: self.dropped,
            sink_overflows: self.sink_overflows,
            event_overflows: self.event_overflows,
            rejected_commands: self.rejected_commands,
            faults: self.faults,
            wake_ns: q(&self.wake_latency_ns),
            compute_ns: q(&self.compute_ns),
            platform: None,
        }
    }
}

impl LoopStats {
    /// Adds another run's statistics into these (the histograms merged,
    /// the counters summed): several runs' ticks as one sample.
    pub fn merge(&mut self, other: &LoopStats) {
        self.wake_latency_ns.merge(&other.wake_latency_ns);
        self.compute_ns.merge(&other.compute_ns);
        self.ticks += other.ticks;
        self.late += other.late;
        self.overruns += other.overruns;
        self.dropped += other.dropped;
        self.sink_overflows += other.sink_overflows;
        self.event_overflows += other.event_overflows;
        self.rejected_commands += other.rejected_commands;
        self.faults += other.faults;
    }

    /// The machine-readable line the benchmark scripts parse:
    /// `RESULT wake_latency_us p50=… p99=… p99.9=… max=… ticks=… late=… overruns=… dropped=…`.
    pub fn result_line(&self) -> String {
        format!(
            "{} ticks={} late={} overruns={} dropped={}",
            self.wake_latency_ns.result_us("wake_latency_us", 1),
            self.ticks,
            self.late,
            self.overruns,
            self.dropped
        )
    }

    /// `RESULT tick_compute_us p50=… p99=… p99.9=… max=… ticks=…`.
    pub fn compute_result_line(&self) -> String {
        format!(
            "{} ticks={}",
            self.compute_ns.result_us("tick_compute_us", 1),
            self.ticks
        )
    }
}

impl fmt::Display for LoopStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "ticks {}  late {}  overruns {}  dropped {}",
            self.ticks, self.late, self.overruns, self.dropped
        )?;
        writeln!(f, "wake-up latency  {}", self.wake_latency_ns.summary())?;
        writeln!(f, "tick compute     {}", self.compute_ns.summary())?;
        write!(
            f,
            "faults {}  rejected commands {}  frame overflows {}  event overflows {}",
            self.faults, self.rejected_commands, self.sink_overflows, self.event_overflows
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_histogram_without_samples_says_it_measured_nothing() {
        let mut h = Histogram::new();
        assert_eq!(h.summary(), "not measured (no samples)");
        h.record(2_000);
        assert!(h.summary().starts_with("n=1 p50="), "{}", h.summary());
    }

    #[test]
    fn merged_runs_are_one_sample_and_their_counters_add() {
        let (mut a, mut b, mut one) =
            (LoopStats::default(), LoopStats::default(), Histogram::new());
        for v in (1..=99u64).map(|v| v * 1_000) {
            a.compute_ns.record(v);
            one.record(v);
        }
        b.compute_ns.record(500_000);
        one.record(500_000);
        a.ticks = 99;
        b.ticks = 1;
        a.late = 2;
        b.late = 3;
        b.rejected_commands = 4;
        let mut pooled = a.clone();
        pooled.merge(&b);
        assert_eq!(pooled.compute_ns.count(), 100);
        for q in [0.5, 0.99, 0.999, 1.0] {
            assert_eq!(pooled.compute_ns.quantile(q), one.quantile(q), "q {q}");
        }
        assert!(
            pooled.compute_ns.quantile(0.99) < 100_000,
            "the 99th of 100"
        );
        assert_eq!(pooled.compute_ns.max(), 500_000);
        assert_eq!((pooled.ticks, pooled.late), (100, 5));
        assert_eq!(pooled.rejected_commands, 4);
        let line = pooled.compute_result_line();
        assert!(line.starts_with("RESULT tick_compute_us p50="), "{line}");
        assert!(line.ends_with(" max=500.0 ticks=100"), "{line}");
    }

    #[test]
    fn buckets_cover_every_value_and_are_monotonic() {
        let mut last = 0;
        for v in (0..100_000u64).chain([u64::MAX / 3, u64::MAX]) {
            let i = index_of(v);
            assert!(i < BUCKETS);
            assert!(i >= last || v > 100_000);
            last = i;
            assert!(upper_edge(i) >= v, "v={v} edge={}", upper_edge(i));
        }
    }

    #[test]
    fn quantiles_are_within_bucket_resolution() {
        let mut h = Histogram::new();
        for v in 1..=10_000u64 {
            h.record(v * 100);
        }
        let p50 = h.quantile(0.5) as f64;
        assert!((p50 - 500_000.0).abs() / 500_000.0 < 0.02, "{p50}");
        let p99 = h.quantile(0.99) as f64;
        assert!((p99 - 990_000.0).abs() / 990_000.0 < 0.02, "{p99}");
        assert_eq!(h.max(), 1_000_000);
        assert_eq!(h.quantile(1.0), 1_000_000);
    }

    #[test]
    fn one_pass_quantiles_equal_the_single_ones() {
        let mut h = Histogram::new();
        for v in 1..=5_000u64 {
            h.record(v * v);
        }
        let qs = [0.1, 0.5, 0.99, 0.999, 1.0];
        assert_eq!(h.quantiles(qs), qs.map(|q| h.quantile(q)));
        assert_eq!(Histogram::new().quantiles([0.5]), [0]);
    }

    #[test]
    fn empty_histogram_reports_zero() {
        let h = Histogram::new();
        assert_eq!(h.quantile(0.99), 0);
        assert_eq!(h.count(), 0);
    }
}
