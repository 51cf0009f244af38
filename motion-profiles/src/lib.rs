//! motion-profiles: the launch-dynamics models of the seed papers and the
//! bundled TOML profiles, with their loading and validation.

pub mod ags17;
pub mod bm21;
pub mod check;
pub mod integrable;
pub mod key_reference;
pub mod keys;
pub mod mfu;
pub mod output;
pub mod platform;
pub mod platform_keys;
pub mod profile;
pub mod program;
pub mod pulse;
pub mod ww4;

pub use platform::{BUNDLED_PLATFORMS, DEFAULT_PLATFORM, PlatformProfile, load_platform};
pub use profile::{BUNDLED, DEFAULT_PROFILE, ModelProfile, Profile, ProfileError, load};

use rt_core::Model;

/// Something done with whichever model a profile describes (the models are
/// distinct types; the executive is generic over them).
pub trait ModelVisitor {
    /// What the visit returns.
    type Output;
    /// Called with the built model.
    fn visit<M: Model + 'static>(self, model: M) -> Self::Output;
}

/// The model of a profile could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum BuildError {
    /// MFU.
    #[error(transparent)]
    Mfu(#[from] mfu::MfuBuildError),
    /// AGS-17.
    #[error(transparent)]
    Ags17(#[from] ags17::model::Ags17BuildError),
    /// WW-4.
    #[error("ww4: {0}")]
    Ww4(String),
}

/// Builds the profile's model for ticks of `dt_ns` and hands it to `visitor`.
pub fn build<V: ModelVisitor>(
    profile: &Profile,
    dt_ns: u64,
    visitor: V,
) -> Result<V::Output, BuildError> {
    match &profile.model {
        ModelProfile::Mfu(p) => Ok(visitor.visit(mfu::MfuModel::new(p, dt_ns)?)),
        ModelProfile::Bm21(p) => Ok(visitor.visit(bm21::model::Bm21Model::new(p.params(dt_ns)))),
        ModelProfile::Ags17(p) => Ok(visitor.visit(ags17::model::Ags17Model::new(p, dt_ns)?)),
        ModelProfile::Ww4(p) => Ok(visitor.visit(p.build(dt_ns).map_err(BuildError::Ww4)?)),
    }
}

struct Linearise;

impl ModelVisitor for Linearise {
    type Output = rt_core::LinearisedModel;
    fn visit<M: Model + 'static>(self, model: M) -> Self::Output {
        model.linearised()
    }
}

/// The profile's model linearised about its static equilibrium (M, C, K
/// and the coordinates' names), for `launchsim modes`.
pub fn linearised(profile: &Profile) -> Result<rt_core::LinearisedModel, BuildError> {
    build(profile, profile.dt_ns(), Linearise)
}

/// A flight model: where the round of an exit lands.
pub type RoundFlight =
    std::sync::Arc<dyn Fn(&rt_core::model::RoundExit) -> rt_core::model::RoundImpact + Send + Sync>;

/// A check of `set-isolation` settings against a profile's model, run
/// before a command is sent on (it allocates: never on the tick); `Err`
/// names what is wrong.
pub type IsolationCheck =
    std::sync::Arc<dyn Fn(&rt_core::command::IsolationSetting) -> Result<(), String> + Send + Sync>;

/// Settings whose verdicts an isolation check keeps.
pub const ISOLATION_VERDICTS_KEPT: usize = 64;

/// The profile's isolation check; `None` for models without one (every
/// `set-isolation` is refused then).
pub fn isolation_check(profile: &Profile) -> Option<IsolationCheck> {
    match &profile.model {
        ModelProfile::Ww4(p) => {
            let sys = p.stability_system().ok()?;
            let interval = p.pack.salvo_interval_s;
            // A refused setting costs up to ~0.15 s of simulation
            // (`ww4::settle`): the last verdicts are kept, so that a client
            // repeating one cannot keep the control thread busy.
            let memo = std::sync::Mutex::new(Vec::<(
                rt_core::command::IsolationSetting,
                Result<(), String>,
            )>::new());
            Some(std::sync::Arc::new(move |s| {
                if let Ok(m) = memo.lock()
                    && let Some((_, r)) = m.iter().find(|(k, _)| k == s)
                {
                    return r.clone();
                }
                let r = ww4::stability::check_setting(&sys, interval, s);
                if let Ok(mut m) = memo.lock() {
                    if m.len() >= ISOLATION_VERDICTS_KEPT {
                        let _ = m.remove(0);
                    }
                    m.push((*s, r.clone()));
                }
                r
            }))
        }
        _ => None,
    }
}

/// RK4 step of the rocket flights of live runs, s (1 ms is converged to
/// well under a metre: `bm21::flight::fly`).
pub const FLIGHT_STEP_S: f64 = 1e-3;

/// The flight model of the profile's rounds, for models whose rounds fly
/// (BM-21: the 9M22U of seed 001); `None` for the others.
pub fn flight_of(profile: &Profile) -> Option<RoundFlight> {
    match &profile.model {
        ModelProfile::Mfu(_) | ModelProfile::Ags17(_) => None,
        ModelProfile::Ww4(p) => {
            let rocket = p.rocket_params();
            let arm = rocket.roll_arm_m();
            Some(std::sync::Arc::new(move |e: &rt_core::model::RoundExit| {
                ww4::flight::fly_round(&rocket, arm, e, ww4::flight::STEP_S)
            }))
        }
        ModelProfile::Bm21(p) => {
            let rocket = p.rocket_params();
            Some(std::sync::Arc::new(move |e: &rt_core::model::RoundExit| {
                bm21::flight::fly_round(&rocket, e, FLIGHT_STEP_S)
            }))
        }
    }
}
