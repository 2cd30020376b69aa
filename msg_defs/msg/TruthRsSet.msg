# Truth of one RS set (sim bags only; /truth/rs_set, seed 000 section 3).
std_msgs/Header header                       # stamp = the set's spacecraft-clock stamp, as on /sampex/rs_set
uint32 sequence                              # the RS set's sequence number
builtin_interfaces/Time accumulation_start   # true UTC start of its 6 s accumulation
int8 jitter                                  # s, the isolated +-1 s stamp jitter of this set (0 = none)
