# Onboard-ACS state for one TAM sample (seed 000 sections 2 and 4).
uint8 REASON_NONE = 0           # attitude updated
uint8 REASON_SUN_B_SUNLIT = 1   # coast: sun-B angle < 5 deg or > 175 deg in sunlight
uint8 REASON_SUN_B_ECLIPSE = 2  # coast: sun-B angle < 40 deg or > 140 deg in eclipse
uint8 REASON_NO_SUN = 3         # coast: no body sunline (sunlight: not measured; eclipse: none held)
uint8 REASON_BAD_INPUT = 4      # coast: NaN or zero vector, degenerate measured pair, bad stamp
uint8 REASON_NO_EPHEMERIS = 5   # coast: no PS sets around this time (not yet, gap, after the last)
std_msgs/Header header          # frame_id sampex_body; stamp = TAM sample time
bool coast                      # true while the ACS holds its attitude (no AS set)
uint8 reason                    # one of REASON_*
float64 sun_b_angle             # rad, angle between the modelled sunline and modelled field
bool in_eclipse                 # the PS sets say eclipse (the 40/140 deg gate applies)
bool sun_measured               # the fine sun sensor measured the sunline (else held or none)
