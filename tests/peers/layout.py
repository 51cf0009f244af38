"""Prints name, size, alignment and every field offset of the ctypes twins.

    layout.py             the layout
    layout.py event FILE  the fields of the EventRecord whose bytes FILE
                          holds, one "name value" a line: integers as they
                          are, floats as the bits of their f64, then the
                          text and the module's version and text length
"""
import ctypes
import struct
import sys

import launchsim_types as t

if sys.argv[1:2] == ["event"]:
    with open(sys.argv[2], "rb") as f:
        e = t.EventRecord.from_buffer_copy(f.read())
    for name, ty in t.EventRecord._fields_:
        if name == "text":
            continue
        v = getattr(e, name)
        if ty is ctypes.c_double:
            v = struct.unpack("<Q", struct.pack("<d", v))[0]
        print(f"{name} {v}")
    print(f"text {e.text_str()}")
    print(f"EVENT_RECORD_VERSION {t.EVENT_RECORD_VERSION}")
    print(f"EVENT_TEXT_LEN {t.EVENT_TEXT_LEN}")
    sys.exit(0)

for cls in (t.BodyKinematics, t.PlatformSetpoint, t.MotionFrame, t.CommandRecord, t.EventRecord,
            t.StatusRecord):
    print(f"{cls.__name__} size {ctypes.sizeof(cls)} align {ctypes.alignment(cls)} type {cls.type_name()}")
    for name, _ in cls._fields_:
        print(f"{cls.__name__}.{name} {getattr(cls, name).offset}")
