//! The cueing report: one offline launch through the cueing stage. Per
//! degree of freedom it sets the vehicle motion the crew would feel
//! (specific force and angular rate at the cueing point) against what the
//! platform renders (its commanded specific force, tilt included, and
//! angular rate), and lists how much of every limit the run used and the
//! worst-case margin left. Text in `DIR/cueing-report.txt`, figure in
//! `DIR/cueing-report.{png,svg}`.

use std::fmt::Write as _;
use std::path::PathBuf;

use motion_profiles::ModelVisitor;
use rt_core::command::{Command, CommandKind, Handoff, When, command_queue};
use rt_core::cueing::{
    Cueing, DOF_NAMES, PlatformConfig, PlatformState, geometry::specific_force, vehicle_motion,
};
use rt_core::frame::{MotionFrame, STANDARD_GRAVITY_M_PER_S2, flags};
use rt_core::time::{format_ns_as_s, parse_duration_ns, tick_at_or_after};
use rt_core::{Executive, Model};

use crate::plot::{Figure, GREY, HLine, PALETTE, Panel, Series, Written};
use crate::study::{Result, StudyError, invalid};

/// What to report on.
#[derive(Clone, Debug)]
pub struct ReportRequest {
    /// Bundled profile name or path.
    pub profile: String,
    /// Motion platform: bundled name or path.
    pub platform: String,
    /// Directory for the text and the figure (created).
    pub out: PathBuf,
    /// Launch time (default: 1 s after the engage ramp and the cues' fade-in).
    pub fire_at: Option<String>,
    /// Run length (default: 8 s after the launch).
    pub duration: Option<String>,
}

/// What the report made.
#[derive(Debug)]
pub struct Report {
    /// The summary (also in `txt`).
    pub text: String,
    /// `DIR/cueing-report.txt`.
    pub txt: PathBuf,
    /// The figure.
    pub figure: Written,
}

struct Job {
    ticks: u64,
    fire_tick: u64,
    cueing: Cueing,
}

impl ModelVisitor for Job {
    type Output = Result<(Vec<MotionFrame>, rt_core::cueing::CueingStats)>;
    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        let (tx, rx) = command_queue(8);
        for (kind, tick, id) in [
            (CommandKind::Engage, 0, 1),
            (CommandKind::Fire, self.fire_tick, 2),
        ] {
            if tx
                .send(Command {
                    kind,
                    when: When::AtTick(tick),
                    id,
                })
                .is_err()
            {
                invalid!("scheduling the engage and the launch: the queue is full");
            }
        }
        let mut exec = Executive::new(model, self.ticks - 1, Some(rx), Handoff::new(1 << 12))
            .with_platform(self.cueing)
            .map_err(driver::Error::from)?;
        let mut frames = Vec::with_capacity(self.ticks as usize);
        exec.run_offline(0, &mut frames);
        let stats = exec.cueing().map(|c| *c.stats()).unwrap_or_default();
        Ok((frames, stats))
    }
}

/// One DOF's time series: what the vehicle does, what the platform renders.
struct Dof {
    vehicle: Vec<f64>,
    platform: Vec<f64>,
    position: Vec<f64>,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
}

/// The platform's specific force (what a rider feels), platform frame:
/// `Rᵀ (a + g ẑ)`.
fn platform_specific_force(f: &MotionFrame) -> [f64; 3] {
    let p = &f.platform;
    specific_force(
        p.rpy_rad[0],
        p.rpy_rad[1],
        p.rpy_rad[2],
        p.acceleration_m_per_s2,
    )
}

fn series(cfg: &PlatformConfig, frames: &[MotionFrame]) -> Vec<Dof> {
    let h = cfg.geometry.neutral_height_m;
    (0..6)
        .map(|i| {
            let mut d = Dof {
                vehicle: Vec::with_capacity(frames.len()),
                platform: Vec::with_capacity(frames.len()),
                position: Vec::with_capacity(frames.len()),
                velocity: Vec::with_capacity(frames.len()),
                acceleration: Vec::with_capacity(frames.len()),
            };
            for f in frames {
                let m = vehicle_motion(cfg, &f.truck, &f.launcher);
                let p = &f.platform;
                let g = if i == 2 {
                    STANDARD_GRAVITY_M_PER_S2
                } else {
                    0.0
                };
                if i < 3 {
                    d.vehicle.push(m.specific_force[i] - g);
                    d.platform.push(platform_specific_force(f)[i] - g);
                    d.position
                        .push(p.position_m[i] - if i == 2 { h } else { 0.0 });
                    d.velocity.push(p.velocity_m_per_s[i]);
                    d.acceleration.push(p.acceleration_m_per_s2[i]);
                } else {
                    d.vehicle.push(m.angular_velocity[i - 3]);
                    d.platform.push(p.rpy_rate_rad_per_s[i - 3]);
                    d.position.push(p.rpy_rad[i - 3]);
                    d.velocity.push(p.rpy_rate_rad_per_s[i - 3]);
                    d.acceleration.push(p.rpy_acceleration_rad_per_s2[i - 3]);
                }
            }
            d
        })
        .collect()
}

fn peak(v: &[f64]) -> f64 {
    v.iter()
        .copied()
        .fold(0.0, |m: f64, x| if x.abs() > m.abs() { x } else { m })
}

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// Runs the report: one launch through the cueing stage of `a.platform`.
pub fn run(a: &ReportRequest) -> Result<Report> {
    let profile = motion_profiles::load(&a.profile)?;
    let dt_ns = profile.dt_ns();
    let platform = motion_profiles::load_platform(profile.platform_named(&a.platform), dt_ns)?;
    let cfg = platform.config.clone();
    let dt = dt_ns as f64 * 1e-9;
    let fire_ns = match &a.fire_at {
        Some(s) => {
            parse_duration_ns(s).map_err(|e| StudyError::Invalid(format!("--fire-at {s}: {e}")))?
        }
        None => ((cfg.ramp_s + rt_core::cueing::BLEND_S + 1.0) * 1e9) as u64,
    };
    let duration_ns = match &a.duration {
        Some(s) => {
            parse_duration_ns(s).map_err(|e| StudyError::Invalid(format!("--duration {s}: {e}")))?
        }
        None => fire_ns + 8_000_000_000,
    };
    if fire_ns >= duration_ns {
        invalid!("--fire-at must lie before the end of the run (--duration)");
    }
    let ticks = tick_at_or_after(duration_ns, dt_ns);
    let fire_tick = tick_at_or_after(fire_ns, dt_ns);
    let job = Job {
        ticks,
        fire_tick,
        cueing: driver::cueing(&platform, dt_ns)?,
    };
    let (frames, stats) = motion_profiles::build(&profile, dt_ns, job)??;
    let Some(at_fire) = frames.get(fire_tick as usize) else {
        invalid!("the run ended before the launch");
    };
    if at_fire.platform.state != PlatformState::Active as u32 {
        invalid!(
            "the platform is not active at the launch ({}): fire later with --fire-at",
            format_ns_as_s(fire_ns)
        );
    }
    let dofs = series(&cfg, &frames);
    let t: Vec<f64> = frames.iter().map(|f| f.sim_time_ns as f64 * 1e-9).collect();

    // Summary over the active part from the launch on.
    let from = fire_tick as usize;
    let mut text = String::new();
    let _ = writeln!(
        text,
        "cueing report: profile {} on platform {} ({}), dt {dt_ns} ns",
        profile.source, platform.source, cfg.name
    );
    let _ = writeln!(
        text,
        "{}",
        cfg.validate(dt_ns as f64 * 1e-9)
            .map(|b| b.describe(cfg.park_time_s))
            .unwrap_or_default()
    );
    let _ = writeln!(
        text,
        "engage at 0 s, launch at {} (tick {fire_tick}), {} ticks; source: launcher weight {}, cueing point {:?} m from the truck, {:?} m from the launcher",
        format_ns_as_s(fire_ns),
        ticks,
        cfg.launcher_weight,
        cfg.point_from_truck_m,
        cfg.point_from_launcher_m
    );
    let _ = writeln!(
        text,
        "\nfelt motion from the launch on (vehicle at the cueing point vs platform; translational: specific force m/s², gravity removed; rotational: rate rad/s)"
    );
    let _ = writeln!(
        text,
        "{:<6} {:>11} {:>11} {:>7} {:>7} | {:>6} {:>6} {:>6} {:>6} | {:>12}",
        "dof",
        "vehicle pk",
        "platform pk",
        "ratio",
        "scale",
        "pos %",
        "vel %",
        "acc %",
        "jerk %",
        "min margin"
    );
    let mut jerk_max = [0.0f64; 6];
    for (i, d) in dofs.iter().enumerate() {
        let l = &cfg.dof[i];
        let vp = peak(&d.vehicle[from..]);
        let pp = peak(&d.platform[from..]);
        let scale = if i < 3 {
            cfg.scale_translation[i]
        } else {
            cfg.scale_rotation[i - 3]
        };
        let pos = &d.position[from..];
        let margin = pos
            .iter()
            .map(|p| (l.max - p).min(p - l.min))
            .fold(f64::INFINITY, f64::min);
        let jerk = max_abs(
            d.acceleration[from..]
                .windows(2)
                .map(|w| (w[1] - w[0]) / dt),
        );
        jerk_max[i] = jerk;
        let (unit, k) = if i < 3 {
            ("m", 1.0)
        } else {
            ("°", 180.0 / std::f64::consts::PI)
        };
        let pct = |v: f64, lim: f64| 100.0 * v / lim;
        let _ = writeln!(
            text,
            "{:<6} {:>+11.4} {:>+11.4} {:>7.3} {:>7.3} | {:>6.1} {:>6.1} {:>6.1} {:>6.1} | {:>10.4} {unit}",
            DOF_NAMES[i],
            vp,
            pp,
            if vp != 0.0 { pp / vp } else { 0.0 },
            scale,
            pct(max_abs(pos.iter().copied()), l.max.min(-l.min)),
            pct(max_abs(d.velocity[from..].iter().copied()), l.velocity),
            pct(
                max_abs(d.acceleration[from..].iter().copied()),
                l.acceleration
            ),
            pct(jerk, l.jerk),
            margin * k,
        );
    }
    let act = &cfg.actuators;
    let (mut lmin, mut lmax) = (f64::INFINITY, f64::NEG_INFINITY);
    for f in &frames[from..] {
        for l in f.platform.actuator_length_m {
            lmin = lmin.min(l);
            lmax = lmax.max(l);
        }
    }
    let _ = writeln!(
        text,
        "\nactuators: {lmin:.4} .. {lmax:.4} m of stroke [{:.4}, {:.4}] m; margins {:.1} mm below, {:.1} mm above",
        act.min_length_m,
        act.max_length_m,
        (lmin - act.min_length_m) * 1e3,
        (act.max_length_m - lmax) * 1e3
    );
    let limited = frames[from..]
        .iter()
        .filter(|f| f.flags & flags::LIMIT_ACTIVE != 0)
        .count();
    let _ = writeln!(
        text,
        "gate limiting in {limited} of {} ticks after the launch ({} in the whole run); input faults {}, watchdog parks {}, unproven brakes {}",
        frames.len() - from,
        stats.limited_ticks,
        stats.input_faults,
        stats.watchdog_parks,
        stats.unproven
    );
    let first_peak = |d: &Dof| {
        // The first extremum of the vehicle signal after the launch, and the
        // platform's value at its own first extremum of the same sign.
        let v = &d.vehicle[from..];
        let p = &d.platform[from..];
        let first = |s: &[f64]| {
            (1..s.len().saturating_sub(1))
                .find(|&k| {
                    s[k].abs() > 1e-9
                        && (s[k] - s[k - 1]) * (s[k + 1] - s[k]) <= 0.0
                        && s[k].abs() > 0.1 * max_abs(s.iter().copied())
                })
                .map(|k| s[k])
        };
        (first(v), first(p))
    };
    if let (Some(v), Some(p)) = first_peak(&dofs[2]) {
        let _ = writeln!(
            text,
            "heave kick: first peak {v:+.3} m/s² at the vehicle, {p:+.3} m/s² on the platform (ratio {:.3}, scale {})",
            p / v,
            cfg.scale_translation[2]
        );
    }
    let io = |what: String| move |source| StudyError::Io { what, source };
    std::fs::create_dir_all(&a.out).map_err(io(format!("--out {}", a.out.display())))?;
    let txt = a.out.join("cueing-report.txt");
    std::fs::write(&txt, &text).map_err(io(format!("writing {}", txt.display())))?;
    let figure = figure(&profile, &cfg, &frames, &dofs, &t, fire_tick, fire_ns, dt);
    let figure = figure.write(&a.out.join("cueing-report"))?;
    Ok(Report { text, txt, figure })
}

/// The figure: felt motion per DOF around the launch (vehicle, vehicle ×
/// scale, platform, with the platform's acceleration or rate limit), the
/// platform's setpoint per DOF over the run with its limits, and the
/// actuator lengths with their stroke.
#[allow(clippy::too_many_arguments)]
fn figure(
    profile: &motion_profiles::Profile,
    cfg: &PlatformConfig,
    frames: &[MotionFrame],
    dofs: &[Dof],
    t: &[f64],
    fire_tick: u64,
    fire_ns: u64,
    dt: f64,
) -> Figure {
    let mut panels = Vec::new();
    let felt_titles = [
        "surge: specific force",
        "sway: specific force",
        "heave: specific force − g",
        "roll rate",
        "pitch rate",
        "yaw rate",
    ];
    // The felt-motion panels zoom on the launch: 0.2 s before to 2 s after.
    let (z0, z1) = (
        fire_tick.saturating_sub((0.2 / dt) as u64) as usize,
        ((fire_tick + (2.0 / dt) as u64) as usize).min(frames.len()),
    );
    for (i, d) in dofs.iter().enumerate() {
        let s = if i < 3 {
            cfg.scale_translation[i]
        } else {
            cfg.scale_rotation[i - 3]
        };
        let zoom = |v: &[f64]| v[z0..z1].to_vec();
        panels.push(Panel {
            title: felt_titles[i].into(),
            x_label: "t [s]".into(),
            y_label: if i < 3 { "m/s²" } else { "rad/s" }.into(),
            series: vec![
                Series::line("vehicle", zoom(t), zoom(&d.vehicle), PALETTE[0]),
                Series::line(
                    format!("vehicle × {s}"),
                    zoom(t),
                    d.vehicle[z0..z1].iter().map(|v| v * s).collect(),
                    GREY,
                ),
                Series::line("platform", zoom(t), zoom(&d.platform), PALETTE[1]),
            ],
            // The platform's own limit in this DOF: its acceleration for
            // the translations (the felt specific force adds tilt's share
            // of gravity on top), its rate for the rotations.
            hlines: {
                let l = &cfg.dof[i];
                let (what, v) = if i < 3 {
                    ("acceleration limit", l.acceleration)
                } else {
                    ("rate limit", l.velocity)
                };
                vec![
                    HLine {
                        label: format!("+{what}"),
                        y: v,
                        color: GREY,
                    },
                    HLine {
                        label: format!("−{what}"),
                        y: -v,
                        color: GREY,
                    },
                ]
            },
            x_names: None,
        });
    }
    let pos_titles = [
        "surge position",
        "sway position",
        "heave position (from neutral)",
        "roll angle",
        "pitch angle",
        "yaw angle",
    ];
    for (i, d) in dofs.iter().enumerate() {
        let l = &cfg.dof[i];
        let limit = |label: &str, y: f64| HLine {
            label: label.into(),
            y,
            color: GREY,
        };
        panels.push(Panel {
            title: pos_titles[i].into(),
            x_label: "t [s]".into(),
            y_label: if i < 3 { "m" } else { "rad" }.into(),
            series: vec![Series::line(
                "platform setpoint",
                t.to_vec(),
                d.position.clone(),
                PALETTE[1],
            )],
            hlines: vec![limit("min limit", l.min), limit("max limit", l.max)],
            x_names: None,
        });
    }
    let act = &cfg.actuators;
    panels.push(Panel {
        title: "actuator lengths".into(),
        x_label: "t [s]".into(),
        y_label: "m".into(),
        series: (0..6)
            .map(|k| {
                Series::line(
                    format!("actuator {}", k + 1),
                    t.to_vec(),
                    frames
                        .iter()
                        .map(|f| f.platform.actuator_length_m[k])
                        .collect(),
                    PALETTE[k],
                )
            })
            .collect(),
        hlines: vec![
            HLine {
                label: "shortest".into(),
                y: act.min_length_m,
                color: GREY,
            },
            HLine {
                label: "longest".into(),
                y: act.max_length_m,
                color: GREY,
            },
        ],
        x_names: None,
    });
    Figure {
        title: format!(
            "launchsim cueing report: {} on {} (launch at {})",
            profile.model_name(),
            cfg.name,
            format_ns_as_s(fire_ns)
        ),
        panels,
        columns: 3,
        panel_px: (520, 320),
    }
}
