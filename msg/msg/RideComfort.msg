# Ride comfort of the metro car at the operator point, rated after ISO 2631-1:1997 Annex C.
# Units are SI (REP 103).

# stamp: time of the evaluation; frame_id: frame the values refer to.
std_msgs/Header header

# Governing frequency-weighted r.m.s. acceleration the class is taken from, m/s^2.
float64 governing_weighted_rms

# Comfort classes of ISO 2631-1 Annex C (governing value in m/s^2; the ranges overlap by design).
uint8 NOT_UNCOMFORTABLE=0        # less than 0.315
uint8 A_LITTLE_UNCOMFORTABLE=1   # 0.315 to 0.63
uint8 FAIRLY_UNCOMFORTABLE=2     # 0.5 to 1
uint8 UNCOMFORTABLE=3            # 0.8 to 1.6
uint8 VERY_UNCOMFORTABLE=4       # 1.25 to 2.5
uint8 EXTREMELY_UNCOMFORTABLE=5  # greater than 2

# One of the constants above (the node documents how it picks one where ranges overlap).
uint8 comfort_class
# Annex C wording of comfort_class, e.g. "fairly uncomfortable".
string comfort_label
# Wording of every Annex C range that contains the governing value (one or two labels).
string[] overlapping_labels

# The same for the worst case over all wheel angles: the governing value no set of wheel
# angles can exceed, m/s^2, and its class (one of the constants above) and wording.
float64 worst_case_governing_weighted_rms
uint8 worst_case_comfort_class
string worst_case_comfort_label

# Train speed the evaluation used, m/s.
float64 speed
# Passenger load as a fraction of the rated passenger mass (1.0 = rated load), dimensionless.
float64 load_fraction
# Wheel rotation frequency, speed / (2 pi wheel radius), Hz.
float64 wheel_frequency
# True when the speed or load input is older than the node's staleness limit.
bool stale_input
