//! Which study each model declares: the one place that knows every model.

use motion_profiles::{ModelProfile, Profile};

use crate::study::{Result, Study, StudyOptions};

/// The study the profile's model declares.
pub fn declared(profile: &Profile, o: &StudyOptions) -> Result<Box<dyn Study>> {
    Ok(match &profile.model {
        ModelProfile::Mfu(_) => Box::new(crate::mfu::LaunchStudy::new(o)?),
        ModelProfile::Bm21(_) => Box::new(crate::bm21::SalvoStudy::new(profile, o)?),
        ModelProfile::Ags17(_) => Box::new(crate::ags17::BurstStudy::new(o)?),
        ModelProfile::Ww4(_) => Box::new(crate::ww4::LaunchStudy::new(o)?),
    })
}
