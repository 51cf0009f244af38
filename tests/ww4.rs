//! The WW-4 through the command line and the recorder: a salvo with its
//! rounds table (every rocket flown), the refusals of profiles the model
//! cannot run (an unstable gain, a stroke beyond the mounts' travel, no
//! burn), a rocket that never leaves the guide as a named stoppage, the
//! modes, a recorded salvo re-simulated bit for bit.

mod common;

use common::*;

const WW4: &str = include_str!("../motion-profiles/profiles/ww4.toml");

/// `sim` of the bundled profile with `from` replaced by `to`, then `args`.
fn sim_edited(name: &str, from: &str, to: &str, args: &[&str]) -> (bool, String, String) {
    common::sim_edited(WW4, "ww4-edited", (name, from, to), args)
}

/// `sim` on an edited bundled profile, refused: its stderr.
fn refused(name: &str, from: &str, to: &str) -> String {
    refused_edit(WW4, "ww4-bad", (name, from, to))
}

/// The rounds table's rows.
fn rows(out: &str) -> Vec<Vec<String>> {
    rounds_rows(out)
}

#[test]
fn a_salvo_fires_the_pack_at_the_fire_controls_interval_and_flies_every_rocket() {
    let (ok, out, err) = run_cli(&[
        "sim",
        "--profile",
        "ww4",
        "--program-at",
        "salvo-4@0.2s",
        "--fire-at",
        "2.5s",
        "--duration",
        "3s",
    ]);
    assert!(ok, "{err}");
    let r = rows(&out);
    assert_eq!(r.len(), 4, "{out}");
    let exits: Vec<f64> = r.iter().map(|r| r[2].parse().expect("exit")).collect();
    for w in exits.windows(2) {
        // 0.5 s apart (the profile's salvo_interval_s).
        assert!((w[1] - w[0] - 0.5).abs() < 2e-3, "{exits:?}");
    }
    for row in &r {
        let range: f64 = row[5].parse().expect("range");
        assert!((3000.0..12000.0).contains(&range), "{row:?}");
    }
    assert!(
        out.contains("rejected fire") && out.contains("no rounds left"),
        "{out}"
    );
}

#[test]
fn profiles_the_model_cannot_run_are_refused_at_load_with_the_reason() {
    let e = refused(
        "unstable.toml",
        "platform_gain = -0.5",
        "platform_gain = 1.5",
    );
    assert!(
        e.contains("`isolation.platform_gain`") && e.contains("unstable"),
        "{e}"
    );
    let e = refused(
        "stroke.toml",
        "servo_stroke_m = 0.03",
        "servo_stroke_m = 0.05",
    );
    assert!(
        e.contains("`isolation.servo_stroke_m`") && e.contains("mounts.travel_m"),
        "{e}"
    );
    let e = refused("burn.toml", "burn_time_s = 1.1", "burn_time_s = 0.0");
    assert!(e.contains("`rocket.burn_time_s`"), "{e}");
    let e = refused("mass.toml", "mass_kg = 350.0", "mass_kg = -350.0");
    assert!(e.contains("`platform.mass_kg`"), "{e}");
    let e = refused(
        "reading.toml",
        "thrust_reaction = \"guide\"",
        "thrust_reaction = \"both\"",
    );
    assert!(e.contains("`rocket.thrust_reaction`"), "{e}");
    let e = refused("road.toml", "road_class = \"C\"", "road_class = \"Q\"");
    assert!(e.contains("`carrier.road_class`"), "{e}");
}

#[test]
fn a_rocket_that_never_leaves_the_guide_is_a_named_stoppage() {
    let (ok, out, err) = sim_edited(
        "weak.toml",
        "exhaust_velocity_m_s = 2000.0",
        "exhaust_velocity_m_s = 300.0",
        &["--fire-at", "0.1s", "--fire-at", "1.5s", "--duration", "2s"],
    );
    assert!(ok, "{err}");
    assert!(out.contains("STOPPAGE with round 1"), "{out}");
    assert!(out.contains("stoppage: reset to clear it"), "{out}");
    assert!(rows(&out).is_empty(), "{out}");
}

#[test]
fn the_launcher_has_modes_for_passive_and_active_mounts() {
    let (ok, out, err) = run_cli(&["modes", "--profile", "ww4"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("y platform heave")
            && out.contains("b guide on its joint")
            && out.contains("passive mounts"),
        "{out}"
    );
    let (ok, active, err) = run_cli(&["modes", "--profile", "ww4", "--isolation", "active"]);
    assert!(ok, "{err}");
    assert!(active.contains("active mounts"), "{active}");
    let (ok, _, err) = run_cli(&["modes", "--profile", "ags17", "--isolation", "active"]);
    assert!(!ok && err.contains("applies to the WW-4"), "{err}");
    // The ideal servo's k_s2 = −0.5 makes the mounts 1.5× stiffer: the
    // heave mode's frequency rises by about √1.5.
    let f = |s: &str| -> f64 {
        s.lines()
            .find(|l| l.contains("platform heave [m] ("))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse().ok())
            .expect("heave mode")
    };
    let ratio = f(&active) / f(&out);
    assert!(
        (ratio - 1.5f64.sqrt()).abs() < 0.1,
        "{ratio}: {out}\n{active}"
    );
}

#[test]
fn a_recorded_salvo_resimulates_bit_for_bit_with_its_round_events() {
    let dir = temp_dir("ww4rec");
    let file = record_quietly(
        &dir.join("rec"),
        &[
            "--profile",
            "ww4",
            "--duration",
            "3s",
            "--engage-at",
            "0s",
            "--program-at",
            "salvo-2@2.0s",
        ],
    );
    let out = resim_ok(&file);
    assert!(
        out.contains("3000 recorded frames") && out.contains("and 2 round impacts identical"),
        "{out}"
    );
    let rec = recordings::reader::read_file(&file).expect("read");
    let exits: Vec<_> = rec.events.iter().filter(|e| e.kind == 10).collect();
    assert_eq!(exits.len(), 2, "{:?}", rec.events);
    for e in &exits {
        assert!((30.0..50.0).contains(&e.muzzle_velocity_m_s), "{e:?}");
        assert!(e.time_in_bore_s > 0.05 && e.time_in_bore_s < 0.1, "{e:?}");
    }
    let impacts: Vec<_> = rec.events.iter().filter(|e| e.kind == 11).collect();
    assert_eq!(impacts.len(), 2, "{:?}", rec.events);
    for e in &impacts {
        assert!((3000.0..12000.0).contains(&e.range_m), "{e:?}");
    }
    // One bit of the second rocket's recorded range: resim names it.
    let err = resim_tampered(&file, impacts[1].range_m);
    assert!(err.contains("round 2") && err.contains("range_m"), "{err}");
}
