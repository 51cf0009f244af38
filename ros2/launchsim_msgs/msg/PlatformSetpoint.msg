# Motion-platform setpoint from the cueing stage and its safety gate
# (rt-core PlatformSetpoint; part of MotionFrame). Pose in the platform base
# frame (z up, origin at the centre of the base joints); angular quantities
# are those of the ZYX Euler angles the gate limits.

float64[3] position_m                        # platform origin, neutral height included, m
float64[4] orientation_xyzw                  # unit quaternion (x, y, z, w)
float64[3] rpy_rad                           # roll, pitch, yaw (ZYX), rad
float64[3] velocity_m_per_s                  # m/s
float64[3] rpy_rate_rad_per_s                # rad/s
float64[3] acceleration_m_per_s2             # m/s²
float64[3] rpy_acceleration_rad_per_s2       # rad/s²
float64[6] actuator_length_m                 # joint centre to joint centre, m
uint32 state                                 # 0 parked, 1 engaging, 2 active, 3 parking, 4 e-stop
uint32 limits                                # bits 0-5: surge, sway, heave, roll, pitch, yaw limited; bit 6: step scaled back
