//! `launchsim profiles` and `launchsim platforms`: the bundled profiles.

use anyhow::Result;

/// Prints bundled profiles as `name[ (default)]<TAB>description`.
fn list<E: std::fmt::Display>(
    bundled: &[(&str, &str)],
    default: &str,
    describe: impl Fn(&str, &str) -> Result<String, E>,
) {
    for (name, text) in bundled {
        let desc = describe(name, text).unwrap_or_else(|e| format!("(does not load: {e})"));
        let mark = if *name == default { " (default)" } else { "" };
        out!("{name}{mark}\t{desc}");
    }
}

/// `launchsim profiles`.
#[derive(clap::Args, Clone, Debug)]
pub struct ProfilesArgs {
    /// Print every key of every model's profile and of the platform
    /// profiles, with its unit, admissible range and meaning (Markdown:
    /// docs/profile-keys.md is this).
    #[arg(long)]
    pub keys: bool,
}

/// `launchsim profiles`.
pub fn profiles(a: ProfilesArgs) -> Result<()> {
    if a.keys {
        print!("{}", motion_profiles::key_reference::reference());
        return Ok(());
    }
    list(
        motion_profiles::BUNDLED,
        motion_profiles::DEFAULT_PROFILE,
        |n, t| {
            motion_profiles::profile::from_text(n, t).map(|p| match p.model {
                motion_profiles::ModelProfile::Mfu(m) => m.description,
                motion_profiles::ModelProfile::Bm21(m) => m.description,
                motion_profiles::ModelProfile::Ags17(m) => m.description,
                motion_profiles::ModelProfile::Ww4(m) => m.description,
            })
        },
    );
    Ok(())
}

/// `launchsim platforms`.
pub fn platforms() -> Result<()> {
    list(
        motion_profiles::BUNDLED_PLATFORMS,
        motion_profiles::DEFAULT_PLATFORM,
        |n, _| motion_profiles::load_platform(n, 1_000_000).map(|p| p.description),
    );
    Ok(())
}
