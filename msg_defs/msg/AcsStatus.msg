# Onboard-ACS state for one TAM sample (seed 000 sections 2 and 4).
uint8 REASON_NONE = 0           # attitude updated
uint8 REASON_SUN_B_SUNLIT = 1   # coast: sun-B angle < 5 deg or > 175 deg in sunlight
uint8 REASON_SUN_B_ECLIPSE = 2  # coast: sun-B angle < 40 deg or > 140 deg in eclipse
uint8 REASON_NO_SUN = 3         # coast: no sunline measured yet
uint8 REASON_BAD_INPUT = 4      # coast: NaN, zero or stale input vector
std_msgs/Header header          # frame_id sampex_body; stamp = TAM sample time
bool coast                      # true while the ACS holds its attitude (no AS set)
uint8 reason                    # one of REASON_*
float64 sun_b_angle             # rad, angle between the modelled sunline and modelled field
bool in_eclipse                 # true in eclipse (last measured body sunline used)
