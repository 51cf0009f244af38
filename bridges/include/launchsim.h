/*
 * launchsim.h: C layout of the records launchsim exchanges over iceoryx2.
 * Twin of rt-core/src/frame.rs (MotionFrame) and bridges/src/wire.rs
 * (CommandRecord, EventRecord); tests/layout.rs compiles this header and
 * checks every size, alignment and offset against the Rust types.
 *
 * iceoryx2 type names (announce them when opening the services):
 *   launchsim/motion   "launchsim_MotionFrame_v2"    launchsim_motion_frame_t
 *   launchsim/command  "launchsim_CommandRecord_v1"  launchsim_command_record_t
 *   launchsim/events   "launchsim_EventRecord_v3"    launchsim_event_record_t
 *   launchsim/status   "launchsim_StatusRecord_v1"   launchsim_status_record_t
 * Little-endian; SI units; frames per ROS REP-103 (see frame.rs).
 */
#ifndef LAUNCHSIM_H
#define LAUNCHSIM_H

#include <stdint.h>

#define LAUNCHSIM_MOTION_FRAME_VERSION 2u
#define LAUNCHSIM_MOTION_FRAME_TYPE_NAME "launchsim_MotionFrame_v2"
#define LAUNCHSIM_COMMAND_RECORD_VERSION 1u
#define LAUNCHSIM_COMMAND_RECORD_TYPE_NAME "launchsim_CommandRecord_v1"
#define LAUNCHSIM_EVENT_RECORD_VERSION 3u
#define LAUNCHSIM_EVENT_RECORD_TYPE_NAME "launchsim_EventRecord_v3"
#define LAUNCHSIM_STATUS_RECORD_VERSION 1u
#define LAUNCHSIM_STATUS_RECORD_TYPE_NAME "launchsim_StatusRecord_v1"
#define LAUNCHSIM_STATUS_NO_PLATFORM 0xffffffffu
#define LAUNCHSIM_MAX_STATUS_PROGRAMS 16

/* MotionFrame.flags */
#define LAUNCHSIM_FLAG_LAUNCH_ACTIVE (1u << 0)
#define LAUNCHSIM_FLAG_FAULT (1u << 1)
#define LAUNCHSIM_FLAG_LATE (1u << 2)
#define LAUNCHSIM_FLAG_AFTER_DROP (1u << 3)
#define LAUNCHSIM_FLAG_LIMIT_ACTIVE (1u << 4)   /* platform gate limited */
#define LAUNCHSIM_FLAG_PARKED (1u << 5)         /* platform parked */
#define LAUNCHSIM_FLAG_PLATFORM_FAULT (1u << 6) /* invalid motion input, or a controller fault */
#define LAUNCHSIM_FLAG_DESCENDING (1u << 7)     /* platform on its way down to park */
/* PlatformSetpoint.state */
#define LAUNCHSIM_PLATFORM_PARKED 0u
#define LAUNCHSIM_PLATFORM_ENGAGING 1u
#define LAUNCHSIM_PLATFORM_ACTIVE 2u
#define LAUNCHSIM_PLATFORM_PARKING 3u
#define LAUNCHSIM_PLATFORM_ESTOP 4u

/* CommandRecord.kind */
#define LAUNCHSIM_CMD_FIRE 1u
#define LAUNCHSIM_CMD_ABORT 2u
#define LAUNCHSIM_CMD_RESET 3u
#define LAUNCHSIM_CMD_PROGRAM 4u
#define LAUNCHSIM_CMD_PAUSE 5u  /* replay only */
#define LAUNCHSIM_CMD_RESUME 6u /* replay only */
#define LAUNCHSIM_CMD_STEP 7u   /* replay only */
#define LAUNCHSIM_CMD_ENGAGE 8u /* platform: parked -> engaging -> active */
#define LAUNCHSIM_CMD_PARK 9u   /* platform: -> parking -> parked */
#define LAUNCHSIM_CMD_ESTOP 10u /* platform: emergency stop to park */
/* vibro-isolation (ww4): mode in shot_count (0 passive, 1 active,
   2 off-faulted); with LAUNCHSIM_CMD_HAS_GAINS the gains k_s1 front, k_s1
   rear, k_s2 front, k_s2 rear as double bit patterns in shot_offsets_ns[0..4] */
#define LAUNCHSIM_CMD_SET_ISOLATION 11u
#define LAUNCHSIM_CMD_OUTPUT 12u /* events only: an output's report on its controller (count = output, shot = health | cause << 8) */
/* CommandRecord.timing */
#define LAUNCHSIM_TIMING_NOW 0u
#define LAUNCHSIM_TIMING_AT 1u
#define LAUNCHSIM_TIMING_AFTER 2u
/* CommandRecord.flags */
#define LAUNCHSIM_CMD_HAS_ELEVATION (1u << 0)
#define LAUNCHSIM_CMD_HAS_GAINS (1u << 1) /* SET_ISOLATION only */

/* EventRecord.kind */
#define LAUNCHSIM_EVENT_ACCEPTED 1u
#define LAUNCHSIM_EVENT_APPLIED 2u
#define LAUNCHSIM_EVENT_REJECTED 3u
#define LAUNCHSIM_EVENT_CANCELLED 4u
#define LAUNCHSIM_EVENT_FAULT 5u
#define LAUNCHSIM_EVENT_DROPPED 6u
#define LAUNCHSIM_EVENT_STATE 7u
#define LAUNCHSIM_EVENT_FLOOD 8u
#define LAUNCHSIM_EVENT_OVERFLOW 9u
#define LAUNCHSIM_EVENT_ROUND_EXIT 10u   /* a round left its tube */
#define LAUNCHSIM_EVENT_ROUND_IMPACT 11u /* its flight to impact */
#define LAUNCHSIM_EVENT_PARKED 12u       /* platform parked: reason = cause, count = ticks */
/* EventRecord.reason (PARKED) */
#define LAUNCHSIM_PARKED_PARK 1u
#define LAUNCHSIM_PARKED_ESTOP 2u
#define LAUNCHSIM_PARKED_WATCHDOG 3u
#define LAUNCHSIM_PARKED_ENGAGE_REFUSED 4u
#define LAUNCHSIM_EVENT_STOPPAGE 13u     /* an automatic weapon's cycle stopped: shot = round */
/* EventRecord.reason (STOPPAGE) */
#define LAUNCHSIM_STOPPAGE_PROJECTILE_STUCK 1u
#define LAUNCHSIM_STOPPAGE_BOLT_STALLED 2u
#define LAUNCHSIM_STOPPAGE_SHORT_RECOIL 3u
#define LAUNCHSIM_EVENT_STOP_STRUCK 14u  /* a physical end stop struck: reason = stop, text = its closing speed */
/* EventRecord.reason (STOP_STRUCK) */
#define LAUNCHSIM_STOP_MOUNT_FRONT 1u
#define LAUNCHSIM_STOP_MOUNT_REAR 2u
#define LAUNCHSIM_STOP_BOLT_REAR 3u
#define LAUNCHSIM_EVENT_MECHANISM 15u  /* a step of the weapon's cycle: reason = mechanism, shot = round, time_in_bore_s = a closing's cycle */
/* EventRecord.reason (MECHANISM) */
#define LAUNCHSIM_MECHANISM_BOLT_CLOSED 1u
#define LAUNCHSIM_MECHANISM_ROUND_FED 2u
/* EventRecord.reason (rejections) */
#define LAUNCHSIM_REASON_NONE 0u
#define LAUNCHSIM_REASON_MALFORMED 1u
#define LAUNCHSIM_REASON_IN_THE_PAST 2u
#define LAUNCHSIM_REASON_BEYOND_END 3u
#define LAUNCHSIM_REASON_BAD_TIME 4u
#define LAUNCHSIM_REASON_BAD_ANGLE 5u
#define LAUNCHSIM_REASON_UNKNOWN_PROGRAM 6u
#define LAUNCHSIM_REASON_PENDING_FULL 7u
#define LAUNCHSIM_REASON_MODEL_REFUSED 8u
#define LAUNCHSIM_REASON_RATE_LIMITED 9u
#define LAUNCHSIM_REASON_QUEUE_FULL 10u
#define LAUNCHSIM_REASON_STOPPING 11u
#define LAUNCHSIM_REASON_PLATFORM_REFUSED 12u

#define LAUNCHSIM_MAX_PROGRAM_SHOTS 40
#define LAUNCHSIM_PROGRAM_NAME_LEN 32
#define LAUNCHSIM_EVENT_TEXT_LEN 96

/* One rigid body (176 bytes). */
typedef struct {
    double position_m[3];                      /* vehicle frame, from equilibrium */
    double orientation_xyzw[4];                /* body in vehicle frame */
    double velocity_m_per_s[3];                /* vehicle frame */
    double angular_velocity_rad_per_s[3];      /* body frame */
    double acceleration_m_per_s2[3];           /* vehicle frame */
    double angular_acceleration_rad_per_s2[3]; /* body frame */
    double specific_force_m_per_s2[3];         /* body frame, (0,0,+g) at rest */
} launchsim_body_kinematics_t;

/* Motion-platform setpoint (232 bytes). Base frame z up; angular values
 * are of the ZYX Euler angles the safety gate limits. */
typedef struct {
    double position_m[3];                  /* platform origin, base frame */
    double orientation_xyzw[4];
    double rpy_rad[3];
    double velocity_m_per_s[3];
    double rpy_rate_rad_per_s[3];
    double acceleration_m_per_s2[3];
    double rpy_acceleration_rad_per_s2[3];
    double actuator_length_m[6];
    uint32_t state;  /* LAUNCHSIM_PLATFORM_* */
    uint32_t limits; /* bits 0-5 DOF limited, bit 6 actuator check */
} launchsim_platform_setpoint_t;

/* One tick (624 bytes, alignment 8). */
typedef struct {
    uint32_t version;
    uint32_t flags;
    uint64_t tick;
    uint64_t sim_time_ns;
    int64_t wall_time_ns; /* CLOCK_REALTIME when the tick ran */
    uint32_t shot_index;
    uint32_t firing_phase;
    launchsim_body_kinematics_t truck;
    launchsim_body_kinematics_t launcher;
    launchsim_platform_setpoint_t platform;
} launchsim_motion_frame_t;

/* A command (408 bytes). */
typedef struct {
    uint32_t version;
    uint32_t kind;
    uint64_t sender;
    uint64_t request_id;
    uint32_t timing;
    uint32_t flags;
    int64_t time_ns;
    double elevation_rad;
    uint32_t shot_count;
    uint32_t reserved;
    int64_t shot_offsets_ns[LAUNCHSIM_MAX_PROGRAM_SHOTS];
    uint8_t program_name[LAUNCHSIM_PROGRAM_NAME_LEN];
} launchsim_command_record_t;

/* An event (256 bytes, layout version 3). Round events: shot = round, the
 * fields from tube on; range/deviation/time of flight for ROUND_IMPACT only
 * (deviation positive right of the laid direction); muzzle velocity, peak
 * pressure and time in bore 0 where the model does not compute them. */
typedef struct {
    uint32_t version;
    uint32_t kind;
    uint64_t seq;
    uint64_t tick;
    uint64_t sim_time_ns;
    int64_t wall_time_ns;
    uint64_t sender;
    uint64_t request_id;
    uint32_t command_kind;
    uint32_t reason;
    uint64_t count;
    uint32_t shot;
    uint32_t shots;
    uint32_t tube;
    uint32_t offset_ns; /* round events: ns after the tick's start */
    double elevation_rad;
    double traverse_rad;
    double range_m;
    double deviation_m;
    double time_of_flight_s;
    double muzzle_velocity_m_s; /* relative to the barrel at exit */
    double peak_pressure_pa;    /* peak chamber pressure of the shot */
    double time_in_bore_s;      /* ignition to exit */
    double reserved;            /* zero */
    uint8_t text[LAUNCHSIM_EVENT_TEXT_LEN]; /* NUL-padded UTF-8 */
} launchsim_event_record_t;

/* launchsim/status: what runs and the loop's statistics, once a second
 * (history 1). 784 bytes, alignment 8. */
typedef struct {
    uint32_t version;           /* LAUNCHSIM_STATUS_RECORD_VERSION */
    uint32_t platform_state;    /* PlatformSetpoint.state, or LAUNCHSIM_STATUS_NO_PLATFORM */
    int64_t wall_time_ns;       /* system clock when published */
    uint64_t dt_ns;             /* tick length */
    uint64_t next_tick;         /* next tick to run at the snapshot */
    uint64_t ticks;
    uint64_t late;
    uint64_t overruns;
    uint64_t dropped;
    uint64_t sink_overflows;    /* frames the sinks could not take */
    uint64_t event_overflows;   /* events the loop could not hand off */
    uint64_t rejected_commands; /* by the executive */
    uint64_t faults;            /* model faults caught */
    uint64_t wake_ns[4];        /* wake-up latency p50, p99, p99.9, max */
    uint64_t compute_ns[4];     /* tick compute p50, p99, p99.9, max */
    uint64_t limited_ticks;     /* ticks the platform's gate limited */
    uint64_t park_bound_ns;     /* park to parked, at most */
    uint64_t estop_bound_ns;    /* e-stop to parked, at most */
    uint32_t program_count;     /* names in programs */
    uint32_t reserved;          /* zero */
    uint8_t model[16];          /* NUL-padded */
    uint8_t profile[64];        /* the profile's source, NUL-padded */
    uint8_t programs[LAUNCHSIM_MAX_STATUS_PROGRAMS][LAUNCHSIM_PROGRAM_NAME_LEN];
} launchsim_status_record_t;

#endif /* LAUNCHSIM_H */
