//! The AGS-17 through the command line and the recorder: bursts and single
//! shots with the rate of fire out of the bolt, the rounds table, the box,
//! the refusals of profiles no physics allows, a recorded burst
//! re-simulated bit for bit with its round events.

mod common;

use common::*;

const AGS17: &str = include_str!("../motion-profiles/profiles/ags17.toml");

/// `sim` on an edited bundled profile, refused: its stderr.
fn refused(name: &str, from: &str, to: &str) -> String {
    refused_edit(AGS17, "ags17-bad", (name, from, to))
}

/// The rounds table's rows.
fn rows(out: &str) -> Vec<Vec<String>> {
    rounds_rows(out)
}

#[test]
fn a_burst_of_five_prints_its_rounds_with_the_rate_of_fire_from_the_bolt() {
    let (ok, out, err) = run_cli(&[
        "sim",
        "--profile",
        "ags17",
        "--program-at",
        "burst-5@0.5s",
        "--duration",
        "2s",
    ]);
    assert!(ok, "{err}");
    let r = rows(&out);
    assert_eq!(r.len(), 5, "{out}");
    for (k, row) in r.iter().enumerate() {
        assert_eq!(row[0], (k + 1).to_string());
        let peak: f64 = row[2].parse().expect("peak");
        let v: f64 = row[3].parse().expect("muzzle");
        // The calibrated round: 108.6 MPa, 183 m/s (seed 003).
        assert!(
            (peak - 108.6).abs() < 1.0 && (v - 183.1).abs() < 2.0,
            "{row:?}"
        );
        // 0.1092 s (the calibration's first cycle); later cycles move with
        // the gun's bounce by a few per cent. The last round's is its
        // closing's: ignition to the moment the next could fire.
        let cycle: f64 = row[5].parse().expect("cycle");
        assert!((cycle - 0.1092).abs() < 0.006, "{row:?}");
    }
    assert!(
        out.contains("launches 5") && out.contains("fault frames 0"),
        "{out}"
    );
    assert!(out.contains("  bolt: 5 closings, 5 rounds fed, "), "{out}");
    // Offline, the loop's clock measured nothing, and says so.
    assert!(
        out.contains("wake-up latency  not measured (no samples)")
            && out.contains("tick compute     not measured (no samples)"),
        "{out}"
    );

    // A single shot is one round.
    let (ok, out, err) = run_cli(&[
        "sim",
        "--profile",
        "ags17",
        "--fire-at",
        "0.1s",
        "--duration",
        "1s",
    ]);
    assert!(ok, "{err}");
    let r = rows(&out);
    assert_eq!(r.len(), 1, "{out}");
    let cycle: f64 = r[0][5].parse().expect("a single shot's cycle");
    assert!((cycle - 0.1092).abs() < 1e-3, "{out}");
}

#[test]
fn a_paced_run_prints_the_guns_rounds_table() {
    // The table was an empty header in `run`: the flight thread's (empty)
    // impacts were taken for a rocket's table.
    let (ok, out, err) = run_cli(&[
        "run",
        "--profile",
        "ags17",
        "--fire-at",
        "100ms",
        "--duration",
        "600ms",
        "--no-rt",
        "--no-ros",
        "--no-iceoryx",
        "--no-record",
        "--no-foxglove",
    ]);
    assert!(ok, "{err}");
    let r = rows(&out);
    assert_eq!(r.len(), 1, "{out}");
    assert!(
        (r[0][2].parse::<f64>().expect("peak") - 108.6).abs() < 1.0,
        "{out}"
    );
    assert!(out.contains("  bolt: 1 closing, 1 round fed, "), "{out}");
}

#[test]
fn the_box_runs_empty_then_launches_are_refused_naming_why() {
    let (ok, out, err) = run_cli(&[
        "sim",
        "--profile",
        "ags17",
        "--program-at",
        "box@0.1s",
        "--fire-at",
        "4s",
        "--duration",
        "4.5s",
    ]);
    assert!(ok, "{err}");
    assert_eq!(rows(&out).len(), 29, "{out}");
    assert!(
        out.contains("rejected fire") && out.contains("no rounds left"),
        "{out}"
    );
}

#[test]
fn profiles_no_physics_allows_are_refused_at_load() {
    let e = refused("ign.toml", "ignition_pa = 2.0e6", "ignition_pa = 20.0e6");
    assert!(
        e.contains("`round.ignition_pa`") && e.contains("shot-start"),
        "{e}"
    );
    let e = refused(
        "ae.toml",
        "after_effect_end_pa = 0.2e6",
        "after_effect_end_pa = 0.09e6",
    );
    assert!(
        e.contains("`bolt.after_effect_end_pa`") && e.contains("ambient"),
        "{e}"
    );
    let e = refused("lam.toml", "lambda = -0.16666666666666666", "lambda = -0.6");
    assert!(e.contains("`round.lambda`"), "{e}");
    let e = refused(
        "ef.toml",
        "front_restitution = 0.0",
        "front_restitution = 1.0",
    );
    assert!(e.contains("`bolt.front_restitution`"), "{e}");
    let e = refused("elev.toml", "elevation_deg = 0.0", "elevation_deg = 20.0");
    assert!(
        e.contains("`gun.bolt_at_m`") && e.contains("barrel's axis"),
        "{e}"
    );
    let e = refused("steps.toml", "shot_step_us = 100.0", "shot_step_us = 0.5");
    assert!(
        e.contains("`integration.shot_step_us`") && e.contains("sub-steps per tick"),
        "{e}"
    );
    // A tick the sub-steps would overrun is refused when the model is built
    // (1.5 µs sub-steps: 667 a tick at 1 kHz, 1333 at 500 Hz).
    let dir = temp_dir("ags17-rate");
    let p = dir.join("fine.toml");
    std::fs::write(
        &p,
        AGS17.replacen("shot_step_us = 100.0", "shot_step_us = 1.5", 1),
    )
    .expect("write");
    let p = p.to_str().expect("utf8");
    let (ok, _, err) = run_cli(&["sim", "--profile", p, "--duration", "10ms"]);
    assert!(ok, "{err}");
    let (ok, _, err) = run_cli(&[
        "sim",
        "--profile",
        p,
        "--rate-hz",
        "500",
        "--duration",
        "10ms",
    ]);
    assert!(
        !ok && err.contains("sub-steps of integration.shot_step_us"),
        "{err}"
    );
    let e = refused("neg.toml", "mass_kg = 2.5 ", "mass_kg = -2.5 ");
    assert!(e.contains("`bolt.mass_kg` = -2.5"), "{e}");
    let e = refused("noflow.toml", "hole_area_m2 = 2.0e-6", "hole_area_m2 = 0.0");
    assert!(e.contains("`buffer.hole_area_m2` = 0"), "{e}");
    let e = refused("charge.toml", "charge_kg = 2.8115e-3", "charge_kg = 0.05");
    assert!(
        e.contains("`round.charge_kg`") && e.contains("chamber"),
        "{e}"
    );
    let e = refused("long.toml", "shots = 29", "shots = 30");
    assert!(
        e.contains("program[3].shots") && e.contains("longer than the box"),
        "{e}"
    );
    let e = refused("oil.toml", "oil = \"steol-m\"", "oil = \"water\"");
    assert!(e.contains("buffer.oil") && e.contains("Table 2"), "{e}");
    let e = refused(
        "feet.toml",
        "contact = \"unilateral\"",
        "contact = \"glued\"",
    );
    assert!(e.contains("tripod.contact"), "{e}");
}

/// `sim` of the bundled profile with `from` replaced by `to`, then `args`.
fn sim_edited(name: &str, from: &str, to: &str, args: &[&str]) -> (bool, String, String) {
    common::sim_edited(AGS17, "ags17-edited", (name, from, to), args)
}

#[test]
fn too_little_charge_is_a_named_stoppage_not_a_hang() {
    let (ok, out, err) = sim_edited(
        "weak.toml",
        "charge_kg = 2.8115e-3",
        "charge_kg = 2.0e-4",
        &[
            "--program-at",
            "burst-3@0.1s",
            "--fire-at",
            "0.5s",
            "--duration",
            "1s",
        ],
    );
    assert!(ok, "{err}");
    assert!(
        out.contains("STOPPAGE with round 1") && out.contains("did not leave the bore"),
        "{out}"
    );
    assert!(out.contains("stoppage: reset to clear it"), "{out}");
}

#[test]
fn a_recoil_too_short_to_feed_is_a_named_stoppage() {
    // A groove this narrow brakes the bolt before the feed's end.
    let (ok, out, err) = sim_edited(
        "short.toml",
        "groove_area_m2 = 1.2867e-5",
        "groove_area_m2 = 1.0e-6",
        &["--program-at", "burst-3@0.1s", "--duration", "1s"],
    );
    assert!(ok, "{err}");
    assert!(
        out.contains("STOPPAGE with round 1") && out.contains("short recoil"),
        "{out}"
    );
    assert_eq!(rows(&out).len(), 1, "one round fired: {out}");
}

#[test]
fn the_gun_on_its_tripod_has_modes() {
    let (ok, out, err) = run_cli(&["modes", "--profile", "ags17"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("θy gun body pitch") && out.contains("z gun body heave"),
        "{out}"
    );
}

#[test]
fn a_recorded_burst_resimulates_bit_for_bit_with_its_round_events() {
    let dir = temp_dir("ags17rec");
    let file = record_quietly(
        &dir.join("rec"),
        &[
            "--profile",
            "ags17",
            "--duration",
            "3s",
            "--engage-at",
            "0s",
            "--program-at",
            "burst-5@2.2s",
        ],
    );
    let out = resim_ok(&file);
    assert!(
        out.contains("3000 recorded frames") && out.contains("and 5 round exits identical"),
        "{out}"
    );
    let rec = recordings::reader::read_file(&file).expect("read");
    let exits: Vec<_> = rec.events.iter().filter(|e| e.kind == 10).collect();
    assert_eq!(exits.len(), 5, "{:?}", rec.events);
    for (k, e) in exits.iter().enumerate() {
        assert_eq!(e.shot, k as u32 + 1);
        // The round's own figures travel with its event (record v3).
        assert!((e.muzzle_velocity_m_s - 183.1).abs() < 2.0, "{e:?}");
        assert!((e.peak_pressure_pa - 108.6e6).abs() < 1.0e6, "{e:?}");
        assert!(e.time_in_bore_s > 1e-3 && e.time_in_bore_s < 4e-3, "{e:?}");
        assert!(e.offset_ns > 0 && e.offset_ns <= 1_000_000, "{e:?}");
    }
    // One bit of the third round's recorded muzzle velocity: resim names it.
    let err = resim_tampered(&file, exits[2].muzzle_velocity_m_s);
    assert!(
        err.contains("round 3") && err.contains("muzzle_velocity_m_s"),
        "{err}"
    );
}
