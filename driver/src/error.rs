//! The runners' error: what went wrong, naming the option, file or thread.

use bridges::iox::IoxError;
use bridges::ros::RosError;

/// A run could not be planned, started or finished.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A bad option or input, with what was wrong (`--rate-hz 0: …`).
    #[error("{0}")]
    Invalid(String),
    /// A recording and its re-simulation differ (the message says where).
    #[error("{0}")]
    Differs(String),
    /// A profile or platform profile.
    #[error(transparent)]
    Profile(#[from] motion_profiles::ProfileError),
    /// The profile's model could not be built.
    #[error(transparent)]
    Build(#[from] motion_profiles::BuildError),
    /// The platform does not fit the executive.
    #[error(transparent)]
    Platform(#[from] rt_core::cueing::PlatformError),
    /// iceoryx2.
    #[error(transparent)]
    Iox(#[from] IoxError),
    /// ROS 2.
    #[error(transparent)]
    Ros(#[from] RosError),
    /// The recorder.
    #[error(transparent)]
    Record(#[from] recordings::recorder::RecordError),
    /// Reading a recording.
    #[error(transparent)]
    Read(#[from] recordings::reader::ReadError),
    /// A thread could not be started, or a file written.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// A thread of the run panicked.
    #[error("{0} thread panicked")]
    Panicked(&'static str),
}

impl Error {
    /// An [`Error::Io`] saying what was being done.
    pub fn io(what: impl Into<String>) -> impl FnOnce(std::io::Error) -> Self {
        let what = what.into();
        move |source| Self::Io { what, source }
    }
}

/// `Result` of the runners.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Returns an [`Error::Invalid`] made of a `format!` string.
macro_rules! invalid {
    ($($t:tt)*) => {
        return Err($crate::error::Error::Invalid(format!($($t)*)))
    };
}
pub(crate) use invalid;
