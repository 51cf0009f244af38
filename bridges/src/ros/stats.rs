//! The ROS thread's counters.

/// Counters of the ROS thread.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RosStats {
    /// Frames taken from the handoff.
    pub frames: u64,
    /// Frames published (after decimation).
    pub published: u64,
    /// DDS writes that failed.
    pub write_failures: u64,
    /// Events published.
    pub events: u64,
    /// Commands received on `~/command`.
    pub topic_commands: u64,
    /// Trigger calls received.
    pub service_calls: u64,
    /// Trigger calls answered with success.
    pub service_successes: u64,
    /// Commands not passed on because the command handoff was full.
    pub command_overflows: u64,
    /// Other participants seen declaring a node of this node's name.
    pub name_clashes: u64,
}
