//! What a run is: the request (as the command line gives it), resolved into
//! a [`Plan`] (profile, platform, tick, length, the commands in tick order),
//! and the real-time options of a loop thread.

use motion_profiles::Profile;
use rt_core::command::{Command, CommandKind, When};
use rt_core::cueing::Cueing;
use rt_core::rt_setup::RtConfig;
use rt_core::time::{NS_PER_S, format_ns_as_s, parse_duration_ns, tick_at_or_after};

use crate::error::{Error, Result, invalid};

/// A run as asked for, in the command line's terms (times as `5s`,
/// `1500ms`; programs as `NAME@TIME`).
#[derive(Clone, Debug, Default)]
pub struct RunRequest {
    /// Bundled profile name or path to a profile TOML.
    pub profile: String,
    /// How long to run.
    pub duration: String,
    /// Launch times.
    pub fire_at: Vec<String>,
    /// Programs, `NAME@TIME`.
    pub program_at: Vec<String>,
    /// Do not fly the rounds to impact.
    pub no_flights: bool,
    /// Tick rate overriding the profile's `dt_ns`.
    pub rate_hz: Option<u64>,
    /// Motion platform: bundled name or path.
    pub platform: String,
    /// Engage times.
    pub engage_at: Vec<String>,
    /// Park times.
    pub park_at: Vec<String>,
    /// E-stop times.
    pub estop_at: Vec<String>,
    /// Vibro-isolation settings, `MODE[:K_S1,K_S2]@TIME` (or four gains:
    /// front and rear of each).
    pub isolation_at: Vec<String>,
}

/// A `set-isolation` setting from `MODE`, `MODE:K_S1,K_S2` (both devices
/// alike) or `MODE:K_S1F,K_S1R,K_S2F,K_S2R`, checked against the profile.
pub fn isolation_setting(
    profile: &Profile,
    spec: &str,
) -> Result<rt_core::command::IsolationSetting> {
    let setting = parse_isolation(spec)?;
    let Some(check) = motion_profiles::isolation_check(profile) else {
        invalid!(
            "the {} model has no vibro-isolation to set",
            profile.model_name()
        );
    };
    check(&setting).map_err(Error::Invalid)?;
    Ok(setting)
}

/// [`isolation_setting`]'s syntax alone (a client, which does not know the
/// running profile: the driver checks the rest).
pub fn parse_isolation(spec: &str) -> Result<rt_core::command::IsolationSetting> {
    let (mode, gains) = spec.split_once(':').unwrap_or((spec, ""));
    let code = match mode {
        "passive" => 0,
        "active" => 1,
        "off-faulted" => 2,
        m => invalid!("isolation mode '{m}': passive, active or off-faulted"),
    };
    let gains = if !spec.contains(':') {
        None
    } else if gains.trim().is_empty() {
        invalid!("isolation '{spec}': gains after ':' (K_S1,K_S2 or four), or no ':'");
    } else {
        let v: Vec<f64> = gains
            .split(',')
            .map(|g| g.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|e| Error::Invalid(format!("isolation gains '{gains}': {e}")))?;
        Some(match v[..] {
            [k1, k2] => [k1, k1, k2, k2],
            [a, b, c, d] => [a, b, c, d],
            _ => invalid!(
                "isolation gains '{gains}': two (k_s1,k_s2 for both devices) or four (k_s1 front,rear, k_s2 front,rear)"
            ),
        })
    };
    Ok(rt_core::command::IsolationSetting::new(code, gains))
}

/// Real-time options of the loop thread (shared by `launchsim run` and the benches).
#[derive(clap::Args, Clone, Debug)]
pub struct RtArgs {
    /// SCHED_FIFO priority of the loop thread (1-99).
    #[arg(long, default_value_t = 80, value_parser = clap::value_parser!(i32).range(1..=99))]
    pub rt_priority: i32,
    /// Pin the loop thread to this CPU (default: the last CPU).
    #[arg(long)]
    pub cpu: Option<usize>,
    /// Ask for no real-time measures at all (no SCHED_FIFO, mlockall, affinity).
    #[arg(long)]
    pub no_rt: bool,
    /// Spin on the clock for this many µs before each tick's release, and
    /// sleep only before that. The tick then starts on time. On a virtual
    /// machine a short sleep also keeps the tick's caches warm (the host
    /// runs other work on a vCPU's core during long sleeps: inferred,
    /// BENCHMARKS.md, issue 15). `800` at 1 kHz; at most four fifths of a
    /// tick. 0: sleep to the release.
    #[arg(long, default_value_t = 0)]
    pub spin_us: u64,
}

impl RtArgs {
    /// The loop thread's real-time setup these options ask for, at ticks
    /// of `dt_ns`; refuses a spin of more than four fifths of a tick: the
    /// fifth left asleep is the motion thread's (it runs on the loop's CPU
    /// while the loop sleeps) and keeps the loop's share of its CPU below
    /// the kernel's real-time throttling (95 % by default).
    pub fn config(&self, dt_ns: u64) -> Result<RtConfig> {
        let spin_ns = self.spin_us.saturating_mul(1_000);
        let max_spin_ns = dt_ns / 5 * 4;
        if spin_ns > max_spin_ns {
            invalid!(
                "--spin-us {}: at most four fifths of a tick ({} µs at this rate); the \
                 loop's CPU must sleep the rest",
                self.spin_us,
                max_spin_ns / 1_000
            );
        }
        if self.no_rt {
            return Ok(RtConfig {
                spin_ns,
                ..RtConfig::none()
            });
        }
        let last_cpu = std::thread::available_parallelism().map_or(0, |n| n.get() - 1);
        Ok(RtConfig {
            fifo_priority: Some(self.rt_priority),
            cpu: Some(self.cpu.unwrap_or(last_cpu)),
            spin_ns,
            ..RtConfig::default()
        })
    }
}

/// A run, resolved from its request.
#[derive(Clone)]
pub struct Plan {
    /// The model's profile.
    pub profile: Profile,
    /// The motion platform's profile.
    pub platform: motion_profiles::PlatformProfile,
    /// Tick length, ns.
    pub dt_ns: u64,
    /// Ticks to run.
    pub ticks: u64,
    /// Commands from the command line (`--fire-at`, `--engage-at`, …), in
    /// tick order; ids 1, 2, … in this order.
    pub commands: Vec<(u64, CommandKind)>,
    /// Fly the rounds (not `--no-flights`).
    pub flights: bool,
}

/// Resolves a request: loads the profile and platform, checks every time.
pub fn plan(a: &RunRequest) -> Result<Plan> {
    let profile = motion_profiles::load(&a.profile)?;
    let dt_ns = match a.rate_hz {
        None => profile.dt_ns(),
        Some(0) => invalid!("--rate-hz 0: the rate must be positive"),
        Some(r) if NS_PER_S % r != 0 => {
            invalid!(
                "--rate-hz {r}: 1 s is not a whole number of ns ticks at this rate (dt must be an integer)"
            )
        }
        Some(r) => NS_PER_S / r,
    };
    let (lo, hi) = (
        motion_profiles::profile::MIN_DT_NS,
        motion_profiles::profile::MAX_DT_NS,
    );
    if !(lo..=hi).contains(&dt_ns) {
        invalid!("tick of {dt_ns} ns is outside [{lo}, {hi}] ns");
    }
    let duration_ns =
        parse_duration_ns(&a.duration).map_err(|e| Error::Invalid(format!("--duration: {e}")))?;
    let ticks = tick_at_or_after(duration_ns, dt_ns);
    if ticks == 0 {
        invalid!(
            "--duration {}: must be at least one tick ({dt_ns} ns)",
            a.duration
        );
    }
    // A command takes effect at the first tick at or after its time: one
    // inside the last tick's span would fall after the run's last tick.
    let within = |t: u64, what: &str| -> Result<u64> {
        let tick = tick_at_or_after(t, dt_ns);
        if tick >= ticks {
            invalid!(
                "{what}: after the run's last tick ({} at {}; --duration {}), so it would never take effect",
                ticks - 1,
                format_ns_as_s((ticks - 1) * dt_ns),
                a.duration
            );
        }
        Ok(tick)
    };
    let mut commands = Vec::new();
    for (flag, times, kind) in [
        ("--fire-at", &a.fire_at, CommandKind::Fire),
        ("--engage-at", &a.engage_at, CommandKind::Engage),
        ("--park-at", &a.park_at, CommandKind::Park),
        ("--estop-at", &a.estop_at, CommandKind::EStop),
    ] {
        for f in times {
            let t = parse_duration_ns(f).map_err(|e| Error::Invalid(format!("{flag} {f}: {e}")))?;
            if t >= duration_ns {
                invalid!(
                    "{flag} {f} is at or beyond the end of the run (--duration {})",
                    a.duration
                );
            }
            commands.push((within(t, &format!("{flag} {f}"))?, kind));
        }
    }
    for spec in &a.program_at {
        let (name, at) = spec
            .rsplit_once('@')
            .ok_or_else(|| Error::Invalid(format!("--program-at {spec}: expected NAME@TIME")))?;
        let Some(p) = profile.programs.iter().find(|p| p.name == name) else {
            let known: Vec<&str> = profile.programs.iter().map(|p| p.name.as_str()).collect();
            invalid!(
                "--program-at {spec}: the profile has no program '{name}' (it has: {})",
                if known.is_empty() {
                    "none".to_string()
                } else {
                    known.join(", ")
                }
            );
        };
        let t0 = parse_duration_ns(at)
            .map_err(|e| Error::Invalid(format!("--program-at {spec}: {e}")))?;
        let kind = match p.laying {
            0 => CommandKind::Fire,
            l => CommandKind::FireLaid(l),
        };
        for o in &p.offsets_ns {
            let t = t0.saturating_add(*o);
            if t >= duration_ns {
                invalid!(
                    "--program-at {spec}: its shot at {} is at or beyond the end of the run (--duration {})",
                    format_ns_as_s(t),
                    a.duration
                );
            }
            commands.push((
                within(
                    t,
                    &format!("--program-at {spec}: its shot at {}", format_ns_as_s(t)),
                )?,
                kind,
            ));
        }
    }
    for spec in &a.isolation_at {
        let (what, at) = spec.rsplit_once('@').ok_or_else(|| {
            Error::Invalid(format!("--isolation-at {spec}: expected MODE[:GAINS]@TIME"))
        })?;
        let setting = isolation_setting(&profile, what)
            .map_err(|e| Error::Invalid(format!("--isolation-at {spec}: {e}")))?;
        let t = parse_duration_ns(at)
            .map_err(|e| Error::Invalid(format!("--isolation-at {spec}: {e}")))?;
        if t >= duration_ns {
            invalid!(
                "--isolation-at {spec} is at or beyond the end of the run (--duration {})",
                a.duration
            );
        }
        commands.push((
            within(t, &format!("--isolation-at {spec}"))?,
            CommandKind::SetIsolation(setting),
        ));
    }
    commands.sort_by_key(|c| c.0);
    let spec = profile.platform_named(&a.platform);
    let platform = match motion_profiles::load_platform(spec, dt_ns) {
        Ok(p) => p,
        // The platform's bounds depend on the tick: say so when another
        // rate than the profile's is what makes it fail.
        Err(e)
            if dt_ns != profile.dt_ns()
                && motion_profiles::load_platform(spec, profile.dt_ns()).is_ok() =>
        {
            invalid!(
                "{e} — at this tick: --rate-hz {} (ticks of {}); at the profile's own tick ({}) it loads",
                a.rate_hz.unwrap_or(0),
                format_ns_as_s(dt_ns),
                format_ns_as_s(profile.dt_ns())
            )
        }
        Err(e) => return Err(e.into()),
    };
    Ok(Plan {
        profile,
        platform,
        dt_ns,
        ticks,
        commands,
        flights: !a.no_flights,
    })
}

/// Queues the command-line commands, with ids 1, 2, … in plan order.
pub fn schedule_commands(
    tx: &rt_core::CommandSender,
    commands: &[(u64, CommandKind)],
) -> Result<()> {
    for (i, &(t, kind)) in commands.iter().enumerate() {
        tx.send(Command {
            kind,
            when: When::AtTick(t),
            id: i as u64 + 1,
        })
        .map_err(|_| {
            Error::Invalid(format!(
                "scheduling command-line command {} ({kind} at tick {t}): more than the queue holds",
                i + 1
            ))
        })?;
    }
    Ok(())
}

/// The cueing stage of a plan's platform for ticks of `dt_ns`.
pub fn cueing(platform: &motion_profiles::PlatformProfile, dt_ns: u64) -> Result<Cueing> {
    Cueing::new(platform.config.clone(), dt_ns)
        .map_err(|e| Error::Invalid(format!("{}: `{}`: {}", platform.source, e.key, e.message)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn args(spin_us: u64, no_rt: bool) -> RtArgs {
        RtArgs {
            rt_priority: 80,
            cpu: None,
            no_rt,
            spin_us,
        }
    }

    #[test]
    fn the_spin_reaches_the_loop_and_more_than_four_fifths_of_a_tick_is_refused() {
        assert_eq!(
            args(0, false).config(1_000_000).expect("accepted").spin_ns,
            0
        );
        assert_eq!(
            args(100, false)
                .config(1_000_000)
                .expect("accepted")
                .spin_ns,
            100_000
        );
        assert_eq!(
            args(100, true).config(1_000_000).expect("accepted").spin_ns,
            100_000
        );
        assert_eq!(
            args(800, false)
                .config(1_000_000)
                .expect("accepted")
                .spin_ns,
            800_000
        );
        let e = args(801, false)
            .config(1_000_000)
            .expect_err("refused")
            .to_string();
        assert!(e.contains("--spin-us 801") && e.contains("800 µs"), "{e}");
        assert!(args(401, false).config(500_000).is_err());
        assert!(args(400, false).config(500_000).is_ok());
        assert!(args(u64::MAX, false).config(1_000_000).is_err());
    }
}
