"""ctypes twins of launchsim's iceoryx2 records (rt-core/src/frame.rs,
bridges/src/wire.rs); tests/layout.rs checks every size, alignment and offset
against the Rust types.

Use with the iceoryx2 Python binding (0.10):

    import iceoryx2 as iox2
    from launchsim_types import MotionFrame
    node = iox2.NodeBuilder.new().create(iox2.ServiceType.Ipc)
    svc = node.service_builder(iox2.ServiceName.new("launchsim/motion")) \
              .publish_subscribe(MotionFrame).open()
    sub = svc.subscriber_builder().create()
    sample = sub.receive()
    if sample is not None:
        frame = sample.payload().contents
"""

import ctypes
import os

import iceoryx2 as iox2

MOTION_FRAME_VERSION = 2
COMMAND_RECORD_VERSION = 1
EVENT_RECORD_VERSION = 3
MAX_PROGRAM_SHOTS = 40
PROGRAM_NAME_LEN = 32
EVENT_TEXT_LEN = 96

FLAG_LAUNCH_ACTIVE = 1 << 0
FLAG_FAULT = 1 << 1
FLAG_LATE = 1 << 2
FLAG_AFTER_DROP = 1 << 3
FLAG_LIMIT_ACTIVE = 1 << 4
FLAG_PARKED = 1 << 5
FLAG_PLATFORM_FAULT = 1 << 6
FLAG_DESCENDING = 1 << 7
PLATFORM_PARKED, PLATFORM_ENGAGING, PLATFORM_ACTIVE, PLATFORM_PARKING, PLATFORM_ESTOP = range(5)

CMD_FIRE, CMD_ABORT, CMD_RESET, CMD_PROGRAM, CMD_PAUSE, CMD_RESUME, CMD_STEP = 1, 2, 3, 4, 5, 6, 7
CMD_ENGAGE, CMD_PARK, CMD_ESTOP = 8, 9, 10
# Vibro-isolation (ww4): the mode in shot_count (0 passive, 1 active,
# 2 off-faulted); with CMD_HAS_GAINS the gains k_s1 front, k_s1 rear, k_s2
# front, k_s2 rear as float64 bit patterns in shot_offsets_ns[0:4].
CMD_SET_ISOLATION = 11
CMD_OUTPUT = 12  # events only: an output's report on its controller
TIMING_NOW, TIMING_AT, TIMING_AFTER = 0, 1, 2
CMD_HAS_ELEVATION = 1 << 0
CMD_HAS_GAINS = 1 << 1
(EVENT_ACCEPTED, EVENT_APPLIED, EVENT_REJECTED, EVENT_CANCELLED, EVENT_FAULT,
 EVENT_DROPPED, EVENT_STATE, EVENT_FLOOD, EVENT_OVERFLOW, EVENT_ROUND_EXIT,
 EVENT_ROUND_IMPACT, EVENT_PARKED, EVENT_STOPPAGE, EVENT_STOP_STRUCK,
 EVENT_MECHANISM) = range(1, 16)
PARKED_PARK, PARKED_ESTOP, PARKED_WATCHDOG, PARKED_ENGAGE_REFUSED = 1, 2, 3, 4
STOPPAGE_PROJECTILE_STUCK, STOPPAGE_BOLT_STALLED, STOPPAGE_SHORT_RECOIL = 1, 2, 3
STOP_MOUNT_FRONT, STOP_MOUNT_REAR, STOP_BOLT_REAR = 1, 2, 3
MECHANISM_BOLT_CLOSED, MECHANISM_ROUND_FED = 1, 2

MOTION_SERVICE = "launchsim/motion"
COMMAND_SERVICE = "launchsim/command"
EVENT_SERVICE = "launchsim/events"


class BodyKinematics(ctypes.Structure):
    _fields_ = [
        ("position_m", ctypes.c_double * 3),
        ("orientation_xyzw", ctypes.c_double * 4),
        ("velocity_m_per_s", ctypes.c_double * 3),
        ("angular_velocity_rad_per_s", ctypes.c_double * 3),
        ("acceleration_m_per_s2", ctypes.c_double * 3),
        ("angular_acceleration_rad_per_s2", ctypes.c_double * 3),
        ("specific_force_m_per_s2", ctypes.c_double * 3),
    ]

    @staticmethod
    def type_name() -> str:
        return "launchsim_BodyKinematics_v1"


class PlatformSetpoint(ctypes.Structure):
    _fields_ = [
        ("position_m", ctypes.c_double * 3),
        ("orientation_xyzw", ctypes.c_double * 4),
        ("rpy_rad", ctypes.c_double * 3),
        ("velocity_m_per_s", ctypes.c_double * 3),
        ("rpy_rate_rad_per_s", ctypes.c_double * 3),
        ("acceleration_m_per_s2", ctypes.c_double * 3),
        ("rpy_acceleration_rad_per_s2", ctypes.c_double * 3),
        ("actuator_length_m", ctypes.c_double * 6),
        ("state", ctypes.c_uint32),
        ("limits", ctypes.c_uint32),
    ]

    @staticmethod
    def type_name() -> str:
        return "launchsim_PlatformSetpoint_v1"


class MotionFrame(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("tick", ctypes.c_uint64),
        ("sim_time_ns", ctypes.c_uint64),
        ("wall_time_ns", ctypes.c_int64),
        ("shot_index", ctypes.c_uint32),
        ("firing_phase", ctypes.c_uint32),
        ("truck", BodyKinematics),
        ("launcher", BodyKinematics),
        ("platform", PlatformSetpoint),
    ]

    @staticmethod
    def type_name() -> str:
        return "launchsim_MotionFrame_v2"


class CommandRecord(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("kind", ctypes.c_uint32),
        ("sender", ctypes.c_uint64),
        ("request_id", ctypes.c_uint64),
        ("timing", ctypes.c_uint32),
        ("flags", ctypes.c_uint32),
        ("time_ns", ctypes.c_int64),
        ("elevation_rad", ctypes.c_double),
        ("shot_count", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("shot_offsets_ns", ctypes.c_int64 * MAX_PROGRAM_SHOTS),
        ("program_name", ctypes.c_uint8 * PROGRAM_NAME_LEN),
    ]

    @staticmethod
    def type_name() -> str:
        return "launchsim_CommandRecord_v1"


class EventRecord(ctypes.Structure):
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("kind", ctypes.c_uint32),
        ("seq", ctypes.c_uint64),
        ("tick", ctypes.c_uint64),
        ("sim_time_ns", ctypes.c_uint64),
        ("wall_time_ns", ctypes.c_int64),
        ("sender", ctypes.c_uint64),
        ("request_id", ctypes.c_uint64),
        ("command_kind", ctypes.c_uint32),
        ("reason", ctypes.c_uint32),
        ("count", ctypes.c_uint64),
        ("shot", ctypes.c_uint32),
        ("shots", ctypes.c_uint32),
        ("tube", ctypes.c_uint32),
        ("offset_ns", ctypes.c_uint32),
        ("elevation_rad", ctypes.c_double),
        ("traverse_rad", ctypes.c_double),
        ("range_m", ctypes.c_double),
        ("deviation_m", ctypes.c_double),
        ("time_of_flight_s", ctypes.c_double),
        ("muzzle_velocity_m_s", ctypes.c_double),
        ("peak_pressure_pa", ctypes.c_double),
        ("time_in_bore_s", ctypes.c_double),
        ("reserved", ctypes.c_double),
        ("text", ctypes.c_uint8 * EVENT_TEXT_LEN),
    ]

    @staticmethod
    def type_name() -> str:
        return "launchsim_EventRecord_v3"

    def text_str(self) -> str:
        raw = bytes(self.text)
        return raw.split(b"\0", 1)[0].decode("utf-8", "replace")


STATUS_RECORD_VERSION = 1
STATUS_NO_PLATFORM = 0xFFFFFFFF
MAX_STATUS_PROGRAMS = 16


class StatusRecord(ctypes.Structure):
    """launchsim/status: what runs and the loop's statistics (bridges/src/status.rs)."""
    _fields_ = [
        ("version", ctypes.c_uint32),
        ("platform_state", ctypes.c_uint32),
        ("wall_time_ns", ctypes.c_int64),
        ("dt_ns", ctypes.c_uint64),
        ("next_tick", ctypes.c_uint64),
        ("ticks", ctypes.c_uint64),
        ("late", ctypes.c_uint64),
        ("overruns", ctypes.c_uint64),
        ("dropped", ctypes.c_uint64),
        ("sink_overflows", ctypes.c_uint64),
        ("event_overflows", ctypes.c_uint64),
        ("rejected_commands", ctypes.c_uint64),
        ("faults", ctypes.c_uint64),
        ("wake_ns", ctypes.c_uint64 * 4),
        ("compute_ns", ctypes.c_uint64 * 4),
        ("limited_ticks", ctypes.c_uint64),
        ("park_bound_ns", ctypes.c_uint64),
        ("estop_bound_ns", ctypes.c_uint64),
        ("program_count", ctypes.c_uint32),
        ("reserved", ctypes.c_uint32),
        ("model", ctypes.c_uint8 * 16),
        ("profile", ctypes.c_uint8 * 64),
        ("programs", (ctypes.c_uint8 * PROGRAM_NAME_LEN) * MAX_STATUS_PROGRAMS),
    ]

    @staticmethod
    def type_name() -> str:
        return "launchsim_StatusRecord_v1"


def node(name: str = "launchsim-py"):
    """An iceoryx2 node in launchsim's domain (LAUNCHSIM_IOX_PREFIX, as the driver)."""
    cfg = iox2.config.default()
    prefix = os.environ.get("LAUNCHSIM_IOX_PREFIX", "")
    if prefix:
        cfg.global_cfg.prefix = iox2.FileName.new(prefix)
    return (iox2.NodeBuilder.new().name(iox2.NodeName.new(name))
            .config(cfg).create(iox2.ServiceType.Ipc))
