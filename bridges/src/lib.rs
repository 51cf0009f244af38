//! bridges: the off-loop side of the handoffs. Here, the drain thread that
//! takes frames and events from the loop's bounded lock-free handoffs and
//! hands them to slow consumers (summaries, CSV, later iceoryx2/ROS 2/MCAP).

pub mod drain;
