//! The studies end to end, their figures tested by rendering: the PNG's
//! size, not blank, and the number of series in every panel; the SVG's
//! titles and legends.

use std::path::{Path, PathBuf};

use motion_profiles::profile::ParamValue;
use studies::plot::PALETTE;
use studies::study::Case;
use studies::sweep;
use studies::{StudyOptions, declared};

fn temp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("studies-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// (width, height, RGB pixels).
fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let file = std::io::BufReader::new(std::fs::File::open(path).expect("png"));
    let mut r = png::Decoder::new(file).read_info().expect("header");
    let mut buf = vec![0; r.output_buffer_size().expect("size")];
    let info = r.next_frame(&mut buf).expect("frame");
    buf.truncate(info.buffer_size());
    assert_eq!(info.color_type, png::ColorType::Rgb);
    (info.width, info.height, buf)
}

fn coloured(px: &[u8], c: (u8, u8, u8)) -> usize {
    px.chunks(3).filter(|p| *p == [c.0, c.1, c.2]).count()
}

fn no_progress(_: u64, _: u64) {}

#[test]
fn the_mfu_declares_a_launch_study_that_sweeps_the_attack_angle() {
    let profile = motion_profiles::load("mfu").expect("mfu");
    let param = sweep::parse("attack_angle_deg=30:60:15", &profile).expect("param");
    assert_eq!(param.key, "geometry.attack_angle_deg");
    assert_eq!(
        param.values,
        [30.0, 45.0, 60.0].map(ParamValue::Number).to_vec()
    );
    let study = declared(&profile, &StudyOptions::default()).expect("study");
    assert_eq!(study.quantities().len(), 8);
    let cases = sweep::run(&profile, study.as_ref(), &param, 2, &no_progress).expect("run");
    // At 30° against seed 002: the drop is the calibrated −0.065 rad (§4,
    // Fig. 5); dφ2 within 10 % of Fig. 7's −1.8 rad/s, ddq1 within 10 %
    // of Fig. 8's −5.7 m/s².
    let at30 = &cases[0];
    let paper = at30.paper.as_ref().expect("the paper covers 30°");
    assert!(
        (at30.scores[0] - paper[0]).abs() < 1e-6,
        "{:?}",
        at30.scores
    );
    for i in [1, 5] {
        assert!(
            ((at30.scores[i] - paper[i]) / paper[i]).abs() < 0.1,
            "{}: {} vs the paper's {}",
            study.quantities()[i].key,
            at30.scores[i],
            paper[i]
        );
    }
    assert!(cases[1].paper.is_none() && cases[2].paper.is_none());
    // The steeper the launcher, the smaller its drop (Figs. 2-4 and §4:
    // "for other values of the attack angle … lower").
    assert!(cases[0].scores[0] < cases[1].scores[0] && cases[1].scores[0] < cases[2].scores[0]);
    assert!(cases.iter().all(|c| c.scores[3] > 0.0 && c.scores[3] < 2.5));

    let dir = temp("mfu-sweep");
    let o = sweep::write(
        &dir,
        study.as_ref(),
        &param,
        "attack_angle_deg=30:60:15",
        &cases,
    )
    .expect("written");
    let csv = std::fs::read_to_string(&o.csv).expect("csv");
    assert_eq!(csv.lines().count(), 4);
    assert!(
        csv.starts_with("geometry.attack_angle_deg,launcher_drop_rad,"),
        "{csv}"
    );
    // Eight panels, two columns; ours in each, the paper's where it has a value.
    assert_eq!(o.figure.series, vec![2, 2, 2, 2, 2, 2, 1, 1]);
    let (w, h, px) = decode(&o.figure.png);
    assert_eq!((w, h), o.figure.size);
    assert_eq!((w, h), (1120, 4 * 380 + 36));
    assert!(coloured(&px, PALETTE[0]) > 2000, "the lines are drawn");
    let svg = std::fs::read_to_string(&o.figure.svg).expect("svg");
    for want in [
        "launcher drop, min φ2",
        "geometry.attack_angle_deg",
        "paper",
        "launchsim",
    ] {
        assert!(svg.contains(want), "{want}");
    }
}

#[test]
fn the_mfu_study_sweeps_the_pulse_shape_by_name() {
    let profile = motion_profiles::load("mfu").expect("mfu");
    let param = sweep::parse("launch.shape=rectangular,haversine", &profile).expect("param");
    assert_eq!(
        param.values,
        vec![
            ParamValue::Text("rectangular".into()),
            ParamValue::Text("haversine".into())
        ]
    );
    let study = declared(&profile, &StudyOptions::default()).expect("study");
    let cases = sweep::run(&profile, study.as_ref(), &param, 1, &no_progress).expect("run");
    // Neither shape is the paper's launch (the bundled half-sine): no
    // paper row.
    assert!(cases.iter().all(|c| c.paper.is_none()));
    // The rectangle's jumps: angular accelerations far beyond the haversine's
    // (profiles/mfu.toml's shape table).
    assert!(cases[0].scores[2].abs() > 5.0 * cases[1].scores[2].abs());
    let o = sweep::write(
        &temp("shape"),
        study.as_ref(),
        &param,
        "launch.shape",
        &cases,
    )
    .expect("written");
    let svg = std::fs::read_to_string(&o.figure.svg).expect("svg");
    assert!(svg.contains("rectangular") && svg.contains("haversine"));
    // A name the profile does not know is refused by the profile's own check.
    let param = sweep::parse("launch.shape=square", &profile).expect("param");
    let e = sweep::run(&profile, study.as_ref(), &param, 1, &no_progress).expect_err("refused");
    assert!(e.to_string().contains("square"), "{e}");
}

#[test]
fn the_ags17_burst_study_sweeps_the_oils_the_flow_area_and_the_burst() {
    let profile = motion_profiles::load("ags17").expect("ags17");
    let study = declared(&profile, &StudyOptions::default()).expect("study");
    let param = sweep::parse("buffer.oil=steol-m,ay,petroleum", &profile).expect("param");
    let cases = sweep::run(&profile, study.as_ref(), &param, 2, &no_progress).expect("run");
    // The paper's computed cycle beneath the bundled profile's case only.
    assert!(cases[0].paper.is_some() && cases[1].paper.is_none() && cases[2].paper.is_none());
    let (force, cycle, travel) = (
        |c: &Case| c.scores[0],
        |c: &Case| c.scores[1],
        |c: &Case| c.scores[3],
    );
    // A lighter oil brakes less (eq. 2: the force ∝ the specific weight at
    // a speed): the bolt travels farther and the cycle is shorter…
    assert!(travel(&cases[0]) < travel(&cases[1]) && travel(&cases[1]) < travel(&cases[2]));
    assert!(cycle(&cases[0]) > cycle(&cases[1]) && cycle(&cases[1]) > cycle(&cases[2]));
    // …every case near the calibrated 0.1092 s.
    for c in &cases {
        assert!((cycle(c) - 0.1092).abs() < 0.006, "{:?}", c.scores);
        assert_eq!(
            c.scores[4], 0.0,
            "no rear-stop strike with the designed buffer"
        );
    }
    // A wider flow area brakes less: the bolt runs farther and sooner.
    let param = sweep::parse("flow_area_scale=0.95,1.05", &profile).expect("param");
    let cases = sweep::run(&profile, study.as_ref(), &param, 2, &no_progress).expect("run");
    assert!(
        travel(&cases[0]) < travel(&cases[1]),
        "{:?}",
        cases[0].scores
    );
    assert!(cycle(&cases[0]) > cycle(&cases[1]), "{:?}", cases[0].scores);
    assert!(force(&cases[0]) > 0.0 && force(&cases[1]) > 0.0);
    // The burst's length is the case's: one round has no cycle.
    let param = sweep::parse("burst_rounds=1,3", &profile).expect("param");
    let cases = sweep::run(&profile, study.as_ref(), &param, 2, &no_progress).expect("run");
    assert!(cases[0].scores[1].is_nan() && cases[1].scores[1] > 0.1);
    let o = sweep::write(
        &temp("ags17"),
        study.as_ref(),
        &param,
        "study.burst_rounds",
        &cases,
    )
    .expect("written");
    let svg = std::fs::read_to_string(&o.figure.svg).expect("svg");
    assert!(svg.contains("peak buffer force"), "labels");
    // --shots does not apply: the burst is a profile key.
    let e = declared(
        &profile,
        &StudyOptions {
            shots: Some(3),
            flights: true,
        },
    )
    .err()
    .expect("refused");
    assert!(e.to_string().contains("burst_rounds"), "{e}");
}

#[test]
fn the_bm21_salvo_study_draws_its_spread_beside_the_papers_and_the_impacts() {
    let profile = motion_profiles::load("bm21").expect("bm21");
    let param = sweep::parse("salvo.delay_s=0.46,0.50", &profile).expect("param");
    let study = declared(
        &profile,
        &StudyOptions {
            shots: Some(5),
            flights: true,
        },
    )
    .expect("study");
    let cases = sweep::run(&profile, study.as_ref(), &param, 2, &no_progress).expect("run");
    let table = study.table(&param.key, &cases);
    assert!(
        table.contains("paper | +0.206 -2.201 -2.574 -1.971 -1.426 | -2.043, 0.481"),
        "{table}"
    );
    let o = sweep::write(
        &temp("bm21"),
        study.as_ref(),
        &param,
        "salvo.delay_s=0.46,0.50",
        &cases,
    )
    .expect("written");
    // σ with Table 2's, MSD with Table I's, the impacts: one series per
    // case, the undisturbed launcher's round, the aim line.
    assert_eq!(o.figure.series, vec![2, 2, 4]);
    let (w, h, px) = decode(&o.figure.png);
    assert_eq!((w, h), (1120, 2 * 380 + 36));
    assert!(coloured(&px, PALETTE[1]) > 500 && coloured(&px, PALETTE[0]) > 500);
    let svg = std::fs::read_to_string(&o.figure.svg).expect("svg");
    for want in [
        "seed 000 Table 2",
        "seed 001 Table I",
        "aim line",
        "undisturbed launcher",
    ] {
        assert!(svg.contains(want), "{want}");
    }
}

#[test]
fn sweep_parameters_are_checked_against_the_profile() {
    let mfu = motion_profiles::load("mfu").expect("mfu");
    for (spec, want) in [
        ("nope_deg=1,2", "no such key"),
        ("attack_angle_deg", "expected KEY="),
        ("attack_angle_deg=60:30:5", "START ≤ STOP"),
        ("attack_angle_deg=3,x", "\"x\" is not a number"),
        ("attack_angle_deg=0:1e9:1", "at most 10 000"),
    ] {
        let e = sweep::parse(spec, &mfu).expect_err(spec);
        assert!(e.to_string().contains(want), "{spec}: {e}");
    }
    // --shots is the salvo's: the MFU's cases are one launch each.
    let e = declared(
        &mfu,
        &StudyOptions {
            shots: Some(3),
            flights: true,
        },
    )
    .err()
    .expect("refused");
    assert!(e.to_string().contains("one launch"), "{e}");
}

#[test]
fn the_cueing_report_draws_every_dof_with_its_limits() {
    let dir = temp("cueing");
    let r = studies::cueing_report::run(&studies::cueing_report::ReportRequest {
        profile: "mfu".into(),
        platform: motion_profiles::DEFAULT_PLATFORM.into(),
        out: dir.clone(),
        fire_at: None,
        duration: None,
    })
    .expect("report");
    // Six felt-motion panels (vehicle, vehicle × scale, platform and the
    // platform's ± limit), six setpoints with their two limits, the six
    // actuators with their stroke.
    let mut want = vec![5; 6];
    want.extend([3; 6]);
    want.push(8);
    assert_eq!(r.figure.series, want);
    let (w, h, px) = decode(&r.figure.png);
    assert_eq!((w, h), (3 * 520, 5 * 320 + 36));
    assert!(coloured(&px, PALETTE[1]) > 2000);
    let svg = std::fs::read_to_string(&r.figure.svg).expect("svg");
    for want in [
        "heave: specific force",
        "+acceleration limit",
        "−rate limit",
        "min limit",
        "max limit",
        "actuator 6",
        "longest",
        "t [s]",
    ] {
        assert!(svg.contains(want), "{want}");
    }
    assert_eq!(
        std::fs::read_to_string(&r.txt).expect("txt"),
        r.text,
        "the text file holds the summary"
    );
}

#[test]
fn inspect_draws_each_launch_and_the_impacts() {
    use bridges::ros::msgs::LaunchEvent;
    use bridges::wire::{command_kind, event_kind};
    use recordings::reader::Recording;
    use rt_core::MotionFrame;

    let frames: Vec<MotionFrame> = (0..3000u64)
        .map(|tick| {
            let mut f = MotionFrame {
                tick,
                sim_time_ns: tick * 1_000_000,
                ..MotionFrame::default()
            };
            f.truck.acceleration_m_per_s2[2] = (tick as f64 * 0.01).sin();
            f.launcher.angular_velocity_rad_per_s[1] = (tick as f64 * 0.02).cos();
            f
        })
        .collect();
    let event = |kind: u32, tick: u64| LaunchEvent {
        kind: kind as u8,
        tick,
        command_kind: command_kind::FIRE as u8,
        ..LaunchEvent::default()
    };
    let mut events = vec![
        event(event_kind::APPLIED, 500),
        event(event_kind::APPLIED, 1500),
    ];
    for k in 0..3 {
        let mut e = event(event_kind::ROUND_IMPACT, 600 + k);
        e.range_m = 15_300.0 + 10.0 * k as f64;
        e.deviation_m = -5.0 + 4.0 * k as f64;
        events.push(e);
    }
    let mut meta = std::collections::BTreeMap::new();
    meta.insert("dt_ns".to_string(), "1000000".to_string());
    meta.insert("profile".to_string(), "<bundled bm21>".to_string());
    let rec = Recording {
        metadata: [("launchsim".to_string(), meta)].into(),
        attachments: Vec::new(),
        frames,
        events,
        counts: Default::default(),
        damage: None,
        complete: true,
    };
    assert_eq!(studies::inspect::launches(&rec), vec![500, 1500]);
    let dir = temp("inspect");
    let w = studies::inspect::plot("test.mcap", &rec, &dir).expect("plots");
    assert_eq!(w.len(), 2, "launches and impacts");
    // Six panels, one series per launch; the impacts with the aim line.
    assert_eq!(w[0].series, vec![2; 6]);
    assert_eq!(w[1].series, vec![2]);
    let (width, height, px) = decode(&w[0].png);
    assert_eq!((width, height), (1120, 3 * 340 + 36));
    assert!(coloured(&px, PALETTE[0]) > 500 && coloured(&px, PALETTE[1]) > 500);
    let svg = std::fs::read_to_string(&w[1].svg).expect("svg");
    assert!(svg.contains("3 rounds") && svg.contains("aim line"));
}

#[test]
fn the_ww4_launch_study_shows_the_active_mount_the_readings_and_the_exit_angle() {
    let profile = motion_profiles::load("ww4").expect("ww4");
    let study = declared(&profile, &StudyOptions::default()).expect("study");
    let run = |p: &str| {
        let param = sweep::parse(p, &profile).expect("param");
        sweep::run(&profile, study.as_ref(), &param, 2, &no_progress).expect("run")
    };
    let (peak, rms, heave, elev, rate, range) = (0, 1, 2, 3, 4, 6);
    // Seed 004's claim: the hybrid mount lowers the guide's vibration and
    // the platform's displacement; the paper prints no values (no row).
    // With the bundled k_s2 = −0.5 (the most this servo settles with, with
    // margin: issue 29) by a quarter to a third: 0.75, 0.71, 0.65.
    let c = run("isolation.mode=passive,active");
    assert!(c.iter().all(|c| c.paper.is_none()));
    for k in [peak, rms, heave] {
        assert!(
            c[1].scores[k] < 0.8 * c[0].scores[k],
            "{k}: {:?} {:?}",
            c[0].scores,
            c[1].scores
        );
    }
    // The rocket leaves the less disturbed guide nearer its laid 10°.
    assert!((c[1].scores[elev] - 10.0).abs() < (c[0].scores[elev] - 10.0).abs());
    // The printed reading shakes the launcher an order of magnitude more.
    let c = run("rocket.thrust_reaction=guide,rocket");
    assert!(
        c[0].scores[peak] > 10.0 * c[1].scores[peak],
        "{:?} {:?}",
        c[0].scores,
        c[1].scores
    );
    // Fig. 11: a lower exit angle, a shorter flight.
    let c = run("guide.elevation_deg=6,8,10");
    assert!(c[0].scores[range] < c[1].scores[range] && c[1].scores[range] < c[2].scores[range]);
    assert!(
        c.iter()
            .all(|c| c.scores[rate] < 0.0 && c.scores[range] > 1000.0)
    );
    // Figs. 11-12 prescribed: 10°/8°/6° and 0/−0.2/−0.4 rad/s at exit.
    let prescribed = sweep::with_set(&profile, "study.exit=prescribed").expect("set");
    let run_p = |p: &str| {
        let param = sweep::parse(p, &prescribed).expect("param");
        sweep::run(&prescribed, study.as_ref(), &param, 2, &no_progress).expect("run")
    };
    let c = run_p("study.exit_elevation_deg=10,8,6");
    assert!(c[0].scores[range] > c[1].scores[range] && c[1].scores[range] > c[2].scores[range]);
    assert!((c[2].scores[elev] - 6.0).abs() < 1e-9);
    let c = run_p("study.exit_pitch_rate_rad_s=0,-0.2,-0.4");
    assert!(c[0].scores[range] > c[1].scores[range] && c[1].scores[range] > c[2].scores[range]);
    assert_eq!(c[1].scores[rate], -0.2);
    // Without flights, no range.
    let dry = declared(
        &profile,
        &StudyOptions {
            shots: None,
            flights: false,
        },
    )
    .expect("study");
    let param = sweep::parse("guide.elevation_deg=10", &profile).expect("param");
    let c = sweep::run(&profile, dry.as_ref(), &param, 1, &no_progress).expect("run");
    assert!(c[0].scores[range].is_nan());
}
