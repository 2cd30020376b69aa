# Simulator truth at one sample (sim bags only; /truth/state).
uint8 MODE_SUN_ACQUISITION = 0
uint8 MODE_ORR = 1
uint8 MODE_MORR_RAM = 2
uint8 MODE_MORR_NORAM = 3
uint8 MODE_SPIN = 4
uint8 MODE_SPIN_UP = 5
uint8 MODE_SPIN_DOWN = 6
std_msgs/Header header          # frame_id gei; stamp = sample time (UTC)
geometry_msgs/Quaternion orientation    # sampex_body in gei, (x, y, z, w)
geometry_msgs/Vector3 angular_velocity  # rad/s, body, body rate relative to gei
float64 wheel_speed             # rad/s, momentum wheel about body +Y
uint8 mode                      # pointing law in force, one of MODE_*
bool in_eclipse                 # true in umbra or penumbra
float64 illumination            # 0 (umbra) .. 1 (full sun)
bool acs_coast                  # the simulated spacecraft's own ACS state: coast (no update) at this time; not an independent truth
float64 sun_b_angle             # rad, angle between true sun and true field
geometry_msgs/Vector3 b_true    # T, gei, true field (IGRF of date)
