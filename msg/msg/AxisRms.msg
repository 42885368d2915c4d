# R.m.s. accelerations of one axis at the operator point, split by source.
# Units: m/s^2 for the vertical axis, rad/s^2 for roll and pitch (SI, REP 103).
# track: random track-irregularity response; wheel: deterministic wheel lines
# (unbalance and out-of-roundness); total: sqrt of the sum of both mean squares.
# The wheel part follows the configured wheel-angle model (wheels.phases; by default the
# expected value over independent random wheel angles); *_worst_case is its bound over all
# wheel angles and the total with that bound.

# Overall r.m.s., unweighted, 0.5-20 Hz.
float64 overall_track
float64 overall_wheel
float64 overall_total

# Frequency-weighted r.m.s. (ISO 2631-1 Wk vertical, We roll/pitch), 0.5-20 Hz.
float64 weighted_track
float64 weighted_wheel
float64 weighted_total

# Band r.m.s., unweighted, 4-8 Hz.
float64 band_track
float64 band_wheel
float64 band_total

# Worst case over all wheel angles (same units and bands as above).
float64 overall_wheel_worst_case
float64 overall_total_worst_case
float64 weighted_wheel_worst_case
float64 weighted_total_worst_case
float64 band_wheel_worst_case
float64 band_total_worst_case
