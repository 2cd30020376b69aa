# An injected or scheduled event (sim bags only; /truth/event).
uint8 KIND_TELEMETRY_GAP = 0    # no telemetry of any stream in [start, end)
uint8 KIND_MF_GAP = 1           # no TAM (MF set) samples in [start, end)
uint8 KIND_BAD_QUATERNION = 2   # an isolated bad AS quaternion at start
uint8 KIND_EPHEMERIS_OFFSET = 3 # PS ephemeris in-track time offset; value = offset (s) at start
uint8 KIND_MODE_CHANGE = 4      # pointing law changes at start; detail names the new mode
uint8 KIND_COAST = 5            # onboard ACS coast period [start, end)
uint8 KIND_ECLIPSE = 6          # eclipse [start, end)
std_msgs/Header header          # stamp = start of the event
uint8 kind                      # one of KIND_*
builtin_interfaces/Time start   # UTC
builtin_interfaces/Time end     # UTC (equal to start for instantaneous events)
float64 value                   # kind-specific value, SI units (NaN if unused)
string detail                   # human-readable description
