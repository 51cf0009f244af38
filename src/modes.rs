//! `launchsim modes`: eigen-analysis of the profile's linearised model.

use anyhow::{Result, bail};
use clap::Args;

use motion_profiles::ModelProfile;

/// `launchsim modes`.
#[derive(Args, Clone, Debug)]
pub struct ModesArgs {
    /// Bundled profile name or path to a profile TOML.
    #[arg(long, default_value = motion_profiles::DEFAULT_PROFILE)]
    pub profile: String,
    /// Override the launcher's attack angle α0, degrees (MFU).
    #[arg(long)]
    pub attack_angle_deg: Option<f64>,
    /// The mounts as passive or as the active mount's equivalent with an
    /// ideal servo (WW-4; default: the profile's mode).
    #[arg(long, value_name = "passive|active")]
    pub isolation: Option<String>,
}

pub fn print(a: ModesArgs) -> Result<()> {
    let mut profile = motion_profiles::load(&a.profile)?;
    if let Some(deg) = a.attack_angle_deg {
        if !(0.0..=90.0).contains(&deg) {
            bail!("--attack-angle-deg {deg}: must lie in [0, 90]");
        }
        match &mut profile.model {
            ModelProfile::Mfu(p) => p.geometry.attack_angle_deg = deg,
            ModelProfile::Bm21(_) | ModelProfile::Ags17(_) | ModelProfile::Ww4(_) => {
                bail!(
                    "--attack-angle-deg applies to the MFU; the BM-21's elevation is launcher.elevation_deg, the AGS-17's gun.elevation_deg, the WW-4's guide.elevation_deg in its profile"
                )
            }
        }
    }
    if let Some(mode) = &a.isolation {
        use motion_profiles::ww4::profile::IsolationModeName as M;
        let m = match mode.as_str() {
            "passive" => M::Passive,
            "active" => M::Active,
            _ => bail!("--isolation {mode}: passive or active"),
        };
        match &mut profile.model {
            ModelProfile::Ww4(p) => p.isolation.mode = m,
            _ => bail!("--isolation applies to the WW-4 (ww4), whose mounts have modes"),
        }
    }
    let angle = profile.elevation_deg();
    let what = match &profile.model {
        ModelProfile::Mfu(_) => "attack angle",
        ModelProfile::Bm21(_) => "launcher elevation",
        ModelProfile::Ags17(_) => "barrel elevation (gun body on tripod and ground, bolt closed)",
        ModelProfile::Ww4(p) => match p.isolation.mode {
            motion_profiles::ww4::profile::IsolationModeName::Active => {
                "guide elevation (pack full, active mounts)"
            }
            _ => "guide elevation (pack full, passive mounts)",
        },
    };
    let lin = motion_profiles::linearised(&profile)?;
    let modes = rt_core::modal::modes(&lin)?;
    out!(
        "profile {} (model {}), {what} {angle}°, linearised about static equilibrium",
        profile.source,
        profile.model_name()
    );
    out!(
        " #  f_n [Hz]   zeta     kind          tau [s]   dominant coordinate (share of modal kinetic energy)"
    );
    for (i, m) in modes.iter().enumerate() {
        let kind = if m.oscillatory {
            "oscillatory"
        } else {
            "overdamped"
        };
        let tau = if m.eigenvalue.re < 0.0 {
            -1.0 / m.eigenvalue.re
        } else {
            f64::INFINITY
        };
        out!(
            "{:2}  {:8.3}  {:7.4}  {kind:<12}  {tau:8.4}   {} ({:.0} %)",
            i + 1,
            m.natural_frequency_hz,
            m.damping_ratio,
            lin.coordinates[m.dominant],
            m.dominant_share * 100.0
        );
    }
    Ok(())
}
