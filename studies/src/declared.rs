//! Which study each model declares: the one place that knows every model.

use motion_profiles::{ModelProfile, Profile};

use crate::study::{Result, Study, StudyOptions};

/// The study the profile's model declares.
pub fn declared(profile: &Profile, o: &StudyOptions) -> Result<Box<dyn Study>> {
    Ok(match &profile.model {
        ModelProfile::Mfu(_) => Box::new(crate::mfu::LaunchStudy::new(o)?),
        ModelProfile::Bm21(_) => Box::new(crate::bm21::SalvoStudy::new(profile, o)?),
        ModelProfile::Ags17(_) => Box::new(crate::ags17::BurstStudy::new(o)?),
        // Not built yet (issue 15): absent, and said so.
        ModelProfile::Ww4(_) => {
            return Err(crate::study::StudyError::Invalid(
                "the ww4 model declares no study yet (issue 15: its rockets are not flown, so range and deviation cannot be scored)".into(),
            ));
        }
    })
}
