# Kinematics of one rigid body (rt-core BodyKinematics; part of MotionFrame).
# Linear quantities: the body's reference point in the vehicle frame (REP-103,
# x forward, y left, z up, fixed at the static equilibrium); angular rates and
# the specific force: body frame (FLU), what a strapdown IMU on it reads.

float64[3] position_m                        # displacement from equilibrium, m
float64[4] orientation_xyzw                  # unit quaternion (x, y, z, w)
float64[3] velocity_m_per_s                  # m/s
float64[3] angular_velocity_rad_per_s        # body frame, rad/s
float64[3] acceleration_m_per_s2             # m/s²
float64[3] angular_acceleration_rad_per_s2   # body frame, rad/s²
float64[3] specific_force_m_per_s2           # acceleration minus gravity, body frame: (0, 0, +g) at rest
