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
# The MDF generator's attitude of this PS set (seed 000 sections 3-4): the most recent AS
# quaternion of the day (frozen through coast and gaps; the FIRST quaternion of the day for
# PS sets before it), its direction cosines A = R(q)^T and the boresight angles from it with
# this set's position and model field.  NaN when the day has no AS set.  These are the
# values the ground correction replaces.
geometry_msgs/Quaternion mdf_orientation  # sampex_body in gei (x, y, z, w)
float64 mdf_pitch               # rad, pitch of particles travelling down the boresight
float64 mdf_zenith              # rad, boresight from local vertical
float64 mdf_azimuth             # rad, [0, 2 pi), from geographic north toward east
float64 mdf_quaternion_age      # s, PS time minus the time of the AS set used (< 0: a later one)
