//! `launchsim bench cueing`: the cost of the cueing stage (washout, tilt,
//! inverse kinematics, safety gate) per tick, measured call by call with
//! CLOCK_MONOTONIC on this thread, and the whole tick with and without the
//! platform side by side (same model, same commands, same run).

use anyhow::{Context, Result};
use clap::Args;

use motion_profiles::ModelVisitor;
use rt_core::command::{Command, CommandKind, Handoff, When, command_queue};
use rt_core::cueing::{Cueing, PlatformCommand};
use rt_core::frame::{BodyKinematics, MotionFrame};
use rt_core::pacing::monotonic_ns;
use rt_core::time::parse_duration_ns;
use rt_core::{Executive, Histogram, Model, NullSink};

/// `launchsim bench cueing`.
#[derive(Args, Clone, Debug)]
pub struct CueingBenchArgs {
    /// Bundled profile name or path.
    #[arg(long, default_value = motion_profiles::DEFAULT_PROFILE)]
    pub profile: String,
    /// Motion platform: bundled name or path.
    #[arg(long, default_value = motion_profiles::DEFAULT_PLATFORM)]
    pub platform: String,
    /// Simulated time per scenario.
    #[arg(long, default_value = "60s")]
    pub duration: String,
    /// A launch this often (the MFU scenario).
    #[arg(long, default_value = "2s")]
    pub fire_every: String,
}

struct Frames {
    ticks: u64,
    fire_every: u64,
}

fn commands(ticks: u64, fire_every: u64) -> Result<rt_core::command::CommandReceiver> {
    let (tx, rx) = command_queue(4096);
    tx.send(Command {
        kind: CommandKind::Engage,
        when: When::AtTick(0),
        id: 1,
    })
    .context("engage")?;
    let mut t = fire_every;
    let mut id = 2;
    while t < ticks && fire_every > 0 {
        tx.send(Command {
            kind: CommandKind::Fire,
            when: When::AtTick(t),
            id,
        })
        .context("scheduling launches")?;
        t += fire_every;
        id += 1;
    }
    Ok(rx)
}

impl ModelVisitor for Frames {
    type Output = Result<Vec<MotionFrame>>;
    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let rx = commands(self.ticks, self.fire_every)?;
        let mut exec = Executive::new(model, self.ticks - 1, Some(rx), Handoff::new(1 << 14));
        let mut out = Vec::with_capacity(self.ticks as usize);
        exec.run_offline(0, &mut out);
        Ok(out)
    }
}

/// Whole ticks of the executive, timed one by one, with or without the platform.
struct Ticks {
    ticks: u64,
    fire_every: u64,
    cueing: Option<Cueing>,
}

impl ModelVisitor for Ticks {
    type Output = Result<Histogram>;
    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let rx = commands(self.ticks, self.fire_every)?;
        let mut exec = Executive::new(model, self.ticks - 1, Some(rx), Handoff::new(1 << 14));
        if let Some(c) = self.cueing {
            exec = exec.with_platform(c)?;
        }
        let mut h = Histogram::new();
        for k in 0..self.ticks {
            let t0 = monotonic_ns();
            exec.tick(k as i64, 0, &mut NullSink);
            h.record(monotonic_ns() - t0);
        }
        Ok(h)
    }
}

fn line(name: &str, h: &Histogram) -> String {
    format!("{} us", h.result_us(name, 2))
}

/// `launchsim bench cueing`.
pub fn run(a: CueingBenchArgs) -> Result<()> {
    let profile = motion_profiles::load(&a.profile)?;
    let dt_ns = profile.dt_ns();
    let platform = motion_profiles::load_platform(&a.platform, dt_ns)?;
    let ticks = (parse_duration_ns(&a.duration).context("--duration")? / dt_ns).max(1);
    let fire_every = parse_duration_ns(&a.fire_every).context("--fire-every")? / dt_ns;

    // 1. The cueing stage alone on the vehicle motion of MFU launches.
    let frames = motion_profiles::build(&profile, dt_ns, Frames { ticks, fire_every })??;
    let mut c = driver::cueing(&platform, dt_ns)?;
    let _ = c.command(PlatformCommand::Engage);
    let mut h = Histogram::new();
    for f in &frames {
        let t0 = monotonic_ns();
        let r = c.tick(&f.truck, &f.launcher, f.shot_index, true);
        h.record(monotonic_ns() - t0);
        std::hint::black_box(r);
    }
    out!(
        "cueing stage, {} ticks of {} with a launch every {} ({} limited ticks)",
        frames.len(),
        profile.model_name(),
        a.fire_every,
        c.stats().limited_ticks
    );
    out!("{}", line("cueing_mfu_tick_us", &h));

    // 2. Stress: white noise far beyond the platform's limits on every axis,
    // so the gate brakes, blends and checks strokes all the time.
    let mut c = driver::cueing(&platform, dt_ns)?;
    let _ = c.command(PlatformCommand::Engage);
    let mut rng = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut h = Histogram::new();
    for k in 0..ticks {
        let mut b = BodyKinematics::at_rest();
        if k > 3000 {
            for i in 0..3 {
                b.specific_force_m_per_s2[i] += 100.0 * next();
                b.angular_acceleration_rad_per_s2[i] = 100.0 * next();
                b.angular_velocity_rad_per_s[i] = next();
            }
        }
        let t0 = monotonic_ns();
        let r = c.tick(&b, &b, (k / 2000) as u32, true);
        h.record(monotonic_ns() - t0);
        std::hint::black_box(r);
    }
    out!(
        "cueing stage, {ticks} ticks of white noise at ±100 m/s² and ±100 rad/s² ({} limited ticks)",
        c.stats().limited_ticks
    );
    out!("{}", line("cueing_stress_tick_us", &h));

    // 3. The whole tick with and without the platform, interleaved rounds.
    let mut with = Histogram::new();
    let mut without = Histogram::new();
    for _ in 0..3 {
        for with_platform in [false, true] {
            let cueing = match with_platform {
                true => Some(driver::cueing(&platform, dt_ns)?),
                false => None,
            };
            let job = Ticks {
                ticks,
                fire_every,
                cueing,
            };
            let h = motion_profiles::build(&profile, dt_ns, job)??;
            if with_platform {
                &mut with
            } else {
                &mut without
            }
            .merge(&h);
        }
    }
    out!("whole executive tick, 3 interleaved rounds of {ticks} ticks each:");
    out!("{}", line("tick_without_platform_us", &without));
    out!("{}", line("tick_with_platform_us", &with));
    let [a50, a99] = with.quantiles([0.5, 0.99]);
    let [b50, b99] = without.quantiles([0.5, 0.99]);
    out!(
        "RESULT platform_cost_ratio p50={:.2} p99={:.2}",
        a50 as f64 / b50.max(1) as f64,
        a99 as f64 / b99.max(1) as f64
    );
    Ok(())
}
