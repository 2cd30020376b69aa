# PS set: ephemeris and onboard-model environment every 6 s (seed 000 section 3).
std_msgs/Header header          # frame_id gei (sgp4 TEME used as GEI of date); stamp = PS time (UTC)
uint32 sequence                 # PS set index within the day (0..14399)
geometry_msgs/Point position    # m, gei
geometry_msgs/Vector3 velocity  # m/s, gei
float64 latitude                # rad, geodetic (WGS-84)
float64 longitude               # rad, east positive, (-pi, pi]
float64 altitude                # m above the WGS-84 ellipsoid
geometry_msgs/Vector3 b_model   # T, gei, field of the onboard/ground model (IGRF-1990 + secular variation)
geometry_msgs/Vector3 sun       # unit vector, gei, modelled sun direction
bool in_eclipse                 # true when the spacecraft is in umbra or penumbra
