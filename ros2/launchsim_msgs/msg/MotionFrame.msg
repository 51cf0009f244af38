# One tick of the launchsim driver (rt-core MotionFrame, layout version 2):
# what the loop produced, recorded on <ns>/motion_frame for replay and
# bit-exact re-simulation. Its CDR encoding (little endian, after the 4-byte
# encapsulation header) is byte for byte the 624-byte repr(C) frame the
# iceoryx2 service launchsim/motion carries (every field sits at an offset
# that is a multiple of its size, so CDR adds no padding).

uint32 FLAG_LAUNCH_ACTIVE=1
uint32 FLAG_FAULT=2
uint32 FLAG_LATE=4
uint32 FLAG_AFTER_DROP=8
uint32 FLAG_LIMIT_ACTIVE=16
uint32 FLAG_PARKED=32
uint32 FLAG_PLATFORM_FAULT=64

uint32 version                               # layout version (2)
uint32 flags                                 # FLAG_* bits
uint64 tick                                  # tick index k; sim time is k·dt
uint64 sim_time_ns                           # k·dt, ns
int64 wall_time_ns                           # system clock when the tick ran, ns since the Unix epoch
uint32 shot_index                            # launches since the last reset
uint32 firing_phase                          # model-defined, 0 = no launch force acting
launchsim_msgs/BodyKinematics truck                         # truck body, at its centre of mass
launchsim_msgs/BodyKinematics launcher                      # launcher
launchsim_msgs/PlatformSetpoint platform                    # motion-platform setpoint (zero without a platform)
