# One tyre's estimate in a RideTyres message (/ride/tyres). Units are SI: radii and
# radius-deviation amplitudes in m, ratios dimensionless. A tyre that showed no line has seen
# false, every value below NaN, the flags false and line -1: never 0. Definitions: docs/tyres.md.

# Its position as the model labels it: axle 1 left, axle 1 right, ... axle 4 right.
string position
# Whether its line was found (an out-of-roundness line at its own rolling radius).
bool seen

# Its rolling radius minus the mean rolling radius of the tyres seen, m, with 1 sigma.
float64 relative_radius
float64 relative_radius_sigma

# Radius-deviation amplitude of its out-of-roundness at harmonics 1 and 2 (once and twice per
# revolution), m, with 1 sigma: the ratio below times the configured amplitude.
float64 harmonic1_amplitude
float64 harmonic1_amplitude_sigma
float64 harmonic2_amplitude
float64 harmonic2_amplitude_sigma
# The estimated amplitude over the configured one (the model's wheel.out_of_roundness), with
# 1 sigma. Harmonic 1 carries the unbalance too; harmonic 2 is the tread's shape alone.
float64 harmonic1_ratio
float64 harmonic1_ratio_sigma
float64 harmonic2_ratio
float64 harmonic2_ratio_sigma
# Out of round: harmonic2_ratio at least the node's tyres.flag_ratio.
bool flagged

# The line it was given (0 = the strongest line of this estimate), -1 when not seen.
int32 line
# Whether other tyres share that line (their rolling radii closer than the resolution).
bool line_shared
# Whether the tyres sharing it are told apart by their patterns over the IMU channels (true
# for a line of its own); false: the amplitudes cannot be split among them.
bool line_separable
