# Fine sun sensor (FSS) sample. The FSS boresight is body +Y.
# alpha = atan2(s_x, s_y), beta = atan2(s_z, s_y) for the body sun unit vector s.
std_msgs/Header header          # frame_id sampex_body; stamp = sample time (UTC)
bool sun_present                # false in eclipse or with the sun outside the field of view
float64 alpha                   # rad, telemetry angle about body Z (digitised)
float64 beta                    # rad, telemetry angle about body X (digitised)
geometry_msgs/Vector3 sun_body  # unit vector, sampex_body; zero when sun_present is false
