//! motion-profiles: the launch-dynamics models of the seed papers and the
//! bundled TOML profiles, with their loading and validation.

pub mod mfu;
pub mod profile;
pub mod pulse;

pub use profile::{BUNDLED, DEFAULT_PROFILE, ModelProfile, Profile, ProfileError, load};
