//! The gate's limits hold between an output's samples (issue 18;
//! the argument is in `stations::outputs::sample`): the MFU's launch
//! through the bundled hexapod with its cue scales ×10, so that the gate
//! limits hard, then an e-stop; sampled at controller rates that do and do
//! not divide the loop's; the velocity and acceleration implied by
//! consecutive samples (what a controller interpolating between packets
//! does) checked against the profile's per-DOF and actuator limits.

use motion_profiles::mfu::MfuModel;
use motion_profiles::platform::platform_from_text;
use motion_profiles::{BUNDLED_PLATFORMS, ModelProfile};
use rt_core::cueing::{Cueing, PlatformCommand, PlatformConfig};
use rt_core::frame::{MotionFrame, flags};
use rt_core::model::{Model, ModelOutput};
use stations::outputs::sample::{Sample, Sampler};

const DT_NS: u64 = 1_000_000;

/// Frames of the hard run and the platform it ran on.
fn hard_run() -> (Vec<MotionFrame>, PlatformConfig) {
    let text = BUNDLED_PLATFORMS
        .iter()
        .find(|(n, _)| *n == "hexapod-6dof")
        .expect("bundled")
        .1
        .replace("scale = 0.3", "scale = 3.0")
        .replace("scale = 0.2", "scale = 2.0");
    let p = platform_from_text("hard.toml", &text, DT_NS).expect("accepted");
    let ModelProfile::Mfu(m) = motion_profiles::load("mfu").expect("mfu").model else {
        panic!("mfu")
    };
    let mut model = MfuModel::new(&m, DT_NS).expect("model");
    let mut c = Cueing::new(p.config.clone(), DT_NS).expect("stage");
    c.command(PlatformCommand::Engage).expect("engages");
    let mut out = ModelOutput::default();
    let mut frames = Vec::new();
    for k in 0..9000u64 {
        if k == 4000 {
            model.fire().expect("fires");
        }
        if k == 4600 {
            c.command(PlatformCommand::EStop).expect("e-stop");
        }
        model.step(&mut out);
        let (sp, fl) = c.tick(&out.truck, &out.launcher, out.shot_index, true);
        frames.push(MotionFrame {
            tick: k,
            sim_time_ns: k * DT_NS,
            flags: fl,
            platform: sp,
            ..MotionFrame::default()
        });
    }
    (frames, p.config)
}

/// Largest |Δx|/T ÷ v_max and |Δ²x|/T² ÷ a_max over the six DOFs and over
/// the six actuators.
fn implied(samples: &[Sample], rate: f64, cfg: &PlatformConfig) -> ([f64; 2], [f64; 2]) {
    let t = 1.0 / rate;
    let (mut dof, mut act) = ([0.0f64; 2], [0.0f64; 2]);
    for w in samples.windows(3) {
        for i in 0..6 {
            let l = &cfg.dof[i];
            let v = (w[2].pose[i] - w[1].pose[i]) / t;
            let a = (w[2].pose[i] - 2.0 * w[1].pose[i] + w[0].pose[i]) / (t * t);
            dof[0] = dof[0].max(v.abs() / l.velocity);
            dof[1] = dof[1].max(a.abs() / l.acceleration);
            let v = (w[2].lengths[i] - w[1].lengths[i]) / t;
            let a = (w[2].lengths[i] - 2.0 * w[1].lengths[i] + w[0].lengths[i]) / (t * t);
            act[0] = act[0].max(v.abs() / cfg.actuators.velocity);
            act[1] = act[1].max(a.abs() / cfg.actuators.acceleration);
        }
    }
    (dof, act)
}

#[test]
fn consecutive_samples_imply_motion_within_the_limits_at_any_rate() {
    let (frames, cfg) = hard_run();
    let limited = frames
        .iter()
        .filter(|f| f.flags & flags::LIMIT_ACTIVE != 0)
        .count();
    assert!(limited > 100, "the gate limited hard: {limited} ticks");
    for rate in [60.0, 50.0, 100.0, 120.0, 33.0] {
        let mut s = Sampler::new(rate, 1e-3, cfg.geometry.clone());
        let mut samples = Vec::new();
        for f in &frames {
            s.push(f, |x| samples.push(x));
        }
        assert_eq!(
            samples.len() as f64,
            (8.999 * rate).floor() + 1.0,
            "{rate} Hz"
        );
        let (dof, act) = implied(&samples, rate, &cfg);
        // Velocity between ticks may exceed its tick value by j·dt²/2 at
        // most (module doc): 1e-3 covers it.
        assert!(
            dof[0] <= 1.0 + 1e-3,
            "{rate} Hz: DOF velocity ratio {}",
            dof[0]
        );
        assert!(
            dof[1] <= 1.0 + 1e-9,
            "{rate} Hz: DOF acceleration ratio {}",
            dof[1]
        );
        assert!(
            act[0] <= 1.0,
            "{rate} Hz: actuator velocity ratio {}",
            act[0]
        );
        assert!(
            act[1] <= 1.0,
            "{rate} Hz: actuator acceleration ratio {}",
            act[1]
        );
        // Meaningful: the motion came close to the limits.
        assert!(
            dof[1] > 0.5,
            "{rate} Hz: acceleration ratio only {}",
            dof[1]
        );
    }
}

/// The check can fail: a heave oscillation at 99 % of both the velocity
/// and the acceleration limit (frames consistent to the last bit), sent the
/// naive way — the newest frame at each send instant, 17 then 16 ticks
/// apart at 60 Hz, taken as a period apart by the controller — implies more
/// than the limits (2 % more acceleration, 0.7 % more velocity: a tick of
/// timing error in 16.7 ms, and one tick of velocity turned into apparent
/// acceleration, v·dt/T²). The exact samples stay within.
#[test]
fn the_newest_frame_at_each_instant_breaks_the_limits() {
    let (_, cfg) = hard_run();
    let l = &cfg.dof[2];
    let w = l.acceleration / l.velocity;
    let amp = 0.99 * l.velocity / w;
    let h = cfg.geometry.neutral_height_m;
    let frames: Vec<MotionFrame> = (0..2000u64)
        .map(|k| {
            let t = k as f64 * 1e-3;
            let mut f = MotionFrame {
                tick: k,
                sim_time_ns: k * DT_NS,
                ..MotionFrame::default()
            };
            f.platform.position_m[2] = h + amp * (w * t).sin();
            f.platform.velocity_m_per_s[2] = amp * w * (w * t).cos();
            f
        })
        .collect();
    let rate = 60.0;
    let heave = |samples: &[Sample]| {
        let t = 1.0 / rate;
        let mut m = [0.0f64; 2];
        for x in samples.windows(3) {
            let v = (x[2].pose[2] - x[1].pose[2]) / t;
            let a = (x[2].pose[2] - 2.0 * x[1].pose[2] + x[0].pose[2]) / (t * t);
            m[0] = m[0].max(v.abs() / l.velocity);
            m[1] = m[1].max(a.abs() / l.acceleration);
        }
        m
    };
    let naive: Vec<Sample> = (0..)
        .map(|k: u64| ((k as f64 * 1000.0 / rate).floor()) as usize)
        .take_while(|&i| i < frames.len())
        .map(|i| Sample {
            k: 0,
            pose: [
                0.0,
                0.0,
                frames[i].platform.position_m[2] - h,
                0.0,
                0.0,
                0.0,
            ],
            lengths: [0.0; 6],
            state: 0,
            flags: 0,
        })
        .collect();
    let mut exact = Vec::new();
    let mut s = Sampler::new(rate, 1e-3, cfg.geometry.clone());
    for f in &frames {
        s.push(f, |x| exact.push(x));
    }
    let (n, e) = (heave(&naive), heave(&exact));
    eprintln!("heave velocity, acceleration ratios: naive {n:.4?}, exact {e:.4?}");
    assert!(n[0] > 1.0 && n[1] > 1.01, "naive ratios {n:?}");
    assert!(
        e[0] <= 0.99 + 1e-9 && e[1] <= 0.99 + 1e-9,
        "exact ratios {e:?}"
    );
}
