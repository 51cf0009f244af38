# What the launchsim driver did, on ~/events (reliable, keep last 1000).

uint8 ACCEPTED=1
uint8 APPLIED=2
uint8 REJECTED=3
uint8 CANCELLED=4
uint8 FAULT=5
uint8 DROPPED=6
uint8 STATE=7
uint8 FLOOD=8
uint8 OVERFLOW=9
uint8 ROUND_EXIT=10
uint8 ROUND_IMPACT=11
uint8 PARKED=12
uint8 STOPPAGE=13
uint8 STOP_STRUCK=14
uint8 MECHANISM=15

# Reasons of REJECTED.
uint32 REASON_NONE=0
uint32 REASON_MALFORMED=1
uint32 REASON_IN_THE_PAST=2
uint32 REASON_BEYOND_END=3
uint32 REASON_BAD_TIME=4
uint32 REASON_BAD_ANGLE=5
uint32 REASON_UNKNOWN_PROGRAM=6
uint32 REASON_PENDING_FULL=7
uint32 REASON_MODEL_REFUSED=8
uint32 REASON_RATE_LIMITED=9
uint32 REASON_QUEUE_FULL=10
uint32 REASON_STOPPING=11

# States of STATE.
uint32 STATE_RUNNING=1
uint32 STATE_STOPPING=2

# Causes of PARKED (the platform reached parked; count = ticks it took).
uint32 PARKED_PARK=1
uint32 PARKED_ESTOP=2
uint32 PARKED_WATCHDOG=3
uint32 PARKED_ENGAGE_REFUSED=4

# Kinds of STOPPAGE (an automatic weapon's cycle stopped; shot = the round).
uint32 STOPPAGE_PROJECTILE_STUCK=1
uint32 STOPPAGE_BOLT_STALLED=2
uint32 STOPPAGE_SHORT_RECOIL=3

# Stops of STOP_STRUCK (a physical end stop struck; the text names it with
# the closing speed).
uint32 STOP_MOUNT_FRONT=1
uint32 STOP_MOUNT_REAR=2
uint32 STOP_BOLT_REAR=3

# Steps of MECHANISM (an automatic weapon's cycle; shot = the round; the
# text gives the bolt's speed and, for a closing, the round's cycle).
uint32 MECHANISM_BOLT_CLOSED=1
uint32 MECHANISM_ROUND_FED=2

# Stamp: system clock when the driver published the event.
std_msgs/Header header
# 1, 2, 3, ... per driver run: a gap means lost events.
uint64 seq
uint8 kind
# Tick the event refers to; sim time = tick * dt.
uint64 tick
uint64 sim_time_ns
# The command's sender (0: the driver) and request id.
uint64 sender
uint64 request_id
# LaunchCommand kind of the command, 0 if none.
uint8 command_kind
# REASON_* for REJECTED, STATE_* for STATE, fault kind for FAULT, PARKED_* for PARKED.
uint32 reason
# Dropped ticks (DROPPED), rejected commands (FLOOD), lost items (OVERFLOW),
# the laying of an applied launch (APPLIED; 0 = the profile's, n = the
# laying of the profile program that fired it), ticks from the command to
# parked (PARKED).
uint64 count
# Shot index within the command's program, and the program's length.
uint32 shot
uint32 shots
# ROUND_EXIT (a round left its tube) and ROUND_IMPACT (its flight to
# impact, computed off the loop); 0 in other kinds. shot = the round's place
# in the salvo. The tube (1-40); when in the tick the round left (ns after
# the tick's start); the tube's elevation and traverse at exit (rad,
# traverse positive right); for ROUND_IMPACT the range along the laid
# direction, the deviation from it (m, positive right) and the time of
# flight (s).
uint32 tube
uint32 offset_ns
float64 elevation_rad
float64 traverse_rad
float64 range_m
float64 deviation_m
float64 time_of_flight_s
# Round events: the round's speed relative to the barrel at exit (m/s), the
# shot's peak chamber pressure (Pa) and the time from ignition to exit (s);
# 0 where the model does not compute them (the BM-21's rockets).
float64 muzzle_velocity_m_s
float64 peak_pressure_pa
float64 time_in_bore_s
string text
