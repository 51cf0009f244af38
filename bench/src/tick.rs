//! `launchsim bench tick`: what a tick costs on this CPU, apart from the
//! machine. The same executive, model, cueing stage and launches as
//! `bench loop`, run offline `--reps` times; every run is the same (the
//! executive is deterministic), so each tick's least time over the runs is
//! its cost with whatever the machine did to it (another guest on the host,
//! an interrupt) taken out, and its spread over the runs is what the
//! machine added. `bench loop` is the product's figure; this one says which
//! part of it is the code's.

use anyhow::Result;
use clap::Args;

use motion_profiles::ModelVisitor;
use rt_core::Model;
use rt_core::executive::NullSink;
use rt_core::pacing::monotonic_ns;

use crate::looping::{LaunchArgs, Launches, executive, setup};

/// `launchsim bench tick`.
#[derive(Args, Clone, Debug)]
pub struct TickArgs {
    /// What to run (as `bench loop`).
    #[command(flatten)]
    pub launches: LaunchArgs,
    /// How many identical runs.
    #[arg(long, default_value_t = 15)]
    pub reps: usize,
}

struct Job {
    launches: Launches,
    cueing: Option<rt_core::cueing::Cueing>,
}

impl ModelVisitor for Job {
    /// Each tick's time (ns) in one run.
    type Output = Result<Vec<u64>>;

    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let (mut exec, tx) = executive(model, self.launches, self.cueing)?;
        let mut ns = Vec::with_capacity(self.launches.ticks as usize);
        while exec.next_tick() <= exec.last_tick() {
            let t0 = monotonic_ns();
            exec.tick(0, 0, &mut NullSink);
            ns.push(monotonic_ns() - t0);
        }
        drop(tx);
        Ok(ns)
    }
}

/// The `q` quantile (nearest rank) of sorted `v`, in µs.
fn quantile_us(v: &[u64], q: f64) -> f64 {
    let i = ((v.len() as f64 * q).ceil() as usize).clamp(1, v.len()) - 1;
    v[i] as f64 / 1e3
}

fn summary(v: &mut [u64]) -> String {
    v.sort_unstable();
    format!(
        "n={} p50={:.1}µs p99={:.1}µs p99.9={:.1}µs max={:.1}µs",
        v.len(),
        quantile_us(v, 0.5),
        quantile_us(v, 0.99),
        quantile_us(v, 0.999),
        quantile_us(v, 1.0)
    )
}

/// `launchsim bench tick`.
pub fn run(a: TickArgs) -> Result<()> {
    anyhow::ensure!(a.reps >= 2, "--reps {}: at least 2 runs", a.reps);
    let (profile, launches, cueing, dt_ns) = setup(&a.launches)?;
    let mut runs = Vec::with_capacity(a.reps);
    for _ in 0..a.reps {
        let job = Job {
            launches,
            cueing: cueing.clone(),
        };
        runs.push(motion_profiles::build(&profile, dt_ns, job)??);
    }
    let ticks = runs[0].len();
    anyhow::ensure!(
        runs.iter().all(|r| r.len() == ticks),
        "the runs differ in length"
    );
    let mut least: Vec<u64> = (0..ticks)
        .map(|i| runs.iter().map(|r| r[i]).min().unwrap_or(0))
        .collect();
    let mut all: Vec<u64> = runs.iter().flatten().copied().collect();
    let (l, p) = (summary(&mut least), summary(&mut all));
    out!("tick, least of {} runs  {l}", a.reps);
    out!("tick, every run        {p}");
    out!(
        "RESULT tick_least_us p50={:.1} p99={:.1} p99.9={:.1} all_p99={:.1} reps={} ticks={ticks}",
        quantile_us(&least, 0.5),
        quantile_us(&least, 0.99),
        quantile_us(&least, 0.999),
        quantile_us(&all, 0.99),
        a.reps
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_nearest_rank() {
        let v: Vec<u64> = (1..=100).map(|i| i * 1000).collect();
        assert_eq!(quantile_us(&v, 0.5), 50.0);
        assert_eq!(quantile_us(&v, 0.99), 99.0);
        assert_eq!(quantile_us(&v, 1.0), 100.0);
        assert_eq!(quantile_us(&v[..1], 0.99), 1.0);
    }
}
