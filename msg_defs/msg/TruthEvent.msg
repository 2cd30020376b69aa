# An injected or scheduled event (sim bags only; /truth/event).
uint8 KIND_TELEMETRY_GAP = 0    # no telemetry of any stream in [start, end)
uint8 KIND_MF_GAP = 1           # no TAM (MF set) samples in [start, end)
uint8 KIND_BAD_QUATERNION = 2   # an isolated bad AS quaternion at start
uint8 KIND_EPHEMERIS_OFFSET = 3 # onboard/PS ephemeris lags the craft by value (s) at start: r_ps(t) = r(t - offset(t))
uint8 KIND_MODE_CHANGE = 4      # pointing law changes at start; detail names the new mode
uint8 KIND_COAST = 5            # onboard ACS coast period [start, end)
uint8 KIND_ECLIPSE = 6          # eclipse [start, end)
uint8 KIND_AS_GAP = 7           # no AS sets in [start, end), every other stream present
uint8 KIND_SPIN_TRANSITION = 8  # spin-up or spin-down [start, end) on Table A1 times; value = Table A1 row
uint8 KIND_AS_EARLY = 9         # a spin-mode AS set issued less than 6 s after the previous one
uint8 KIND_FLAG_LABEL = 10      # PS sets in [start, end) should get the Table 1 flag value (truth label)
std_msgs/Header header          # stamp = start of the event
uint8 kind                      # one of KIND_*
builtin_interfaces/Time start   # UTC
builtin_interfaces/Time end     # UTC (equal to start for instantaneous events)
float64 value                   # kind-specific value, SI units (NaN if unused)
float64 value_end               # kind-specific value at end, SI units (NaN if unused)
float64[] model                 # declared time law of value: polynomial coefficients in (t - start) s,
                                # lowest order first, SI (offset: s, s/s, s/s^2); empty if none
string detail                   # human-readable description
