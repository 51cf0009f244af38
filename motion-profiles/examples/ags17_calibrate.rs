//! Calibrates the bundled `ags17` profile's charge, burning impulse and
//! groove area to seed 003's computed peak pressure, muzzle velocity and
//! cycle, and prints the values for `profiles/ags17.toml`:
//! `cargo run --release -p motion-profiles --example ags17_calibrate`.

use motion_profiles::ModelProfile;
use motion_profiles::ags17::calibrate::{PAPER_COMPUTED, fit, measure};

fn main() {
    let profile = motion_profiles::load("ags17").expect("bundled ags17");
    let ModelProfile::Ags17(p) = profile.model else {
        unreachable!("the bundled ags17 profile is an ags17 profile")
    };
    println!("start: {:?}", measure(&p));
    let Some((u, err)) = fit(&p, PAPER_COMPUTED) else {
        eprintln!("a trial did not fire: start nearer");
        std::process::exit(1);
    };
    let mut q = p.clone();
    q.round.charge_kg = u[0];
    q.round.impulse_pa_s = u[1];
    q.buffer.groove_area_m2 = u[2];
    println!("fit: {:?} (largest relative error {err:.2e})", measure(&q));
    println!(
        "charge_kg = {:e}\nimpulse_pa_s = {:e}\ngroove_area_m2 = {:e}",
        u[0], u[1], u[2]
    );
}
