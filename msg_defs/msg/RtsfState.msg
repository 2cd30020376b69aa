# Real-Time Sequential Filter state after an update (seed 002 section 3).
uint8 MODE_INITIALISING = 0     # waiting for the deterministic (TAM-only) initialisation
uint8 MODE_FSS_TAM = 1          # updates from FSS and TAM
uint8 MODE_TAM_ONLY = 2         # updates from TAM alone
uint8 MODE_PROPAGATING = 3      # no usable measurement; propagation only
std_msgs/Header header          # frame_id sampex_body
geometry_msgs/Vector3 rate      # rad/s, body, corrected rate omega(+) (seed 002 eq 8)
geometry_msgs/Vector3 rate_correction   # rad/s, body, Markov rate correction b (seed 002 eq 10)
float64[6] covariance_diagonal  # rad^2 (attitude) and rad^2/s^2 (b), diagonal of P
float64 sun_angle               # rad, angle between predicted and measured sun vectors (NaN if none)
float64 nis                     # normalised innovation squared of the update (NaN if none)
uint8 mode                      # one of MODE_*
