# A command to the launchsim driver, published on ~/command (reliable).
# The driver answers on ~/events with the same request_id: ACCEPTED when
# scheduled, APPLIED when it took effect, REJECTED with a reason.

uint8 FIRE=1
uint8 ABORT=2
uint8 RESET=3
uint8 PROGRAM=4
# Replay only (launchsim replay):
uint8 PAUSE=5
uint8 RESUME=6
uint8 STEP=7

uint8 TIMING_NOW=0
uint8 TIMING_AT=1
uint8 TIMING_AFTER=2

# Sender-chosen id, echoed in the events.
uint64 request_id
# FIRE, ABORT, RESET, PROGRAM; PAUSE, RESUME, STEP for a replay.
uint8 kind
# TIMING_NOW, TIMING_AT (sim time time_ns) or TIMING_AFTER (time_ns after receipt).
uint8 timing
# ns; negative values are rejected.
int64 time_ns
# If true, elevation_rad is the launcher elevation the trainee fires at; the
# driver rejects it when it differs from the model's by more than 0.5 deg.
bool has_elevation
float64 elevation_rad
# PROGRAM: a program of the running profile by name, or empty and ...
string program
# ... shot times from the program's start, ns (1 to 40 shots, non-decreasing).
int64[] shot_offsets_ns
