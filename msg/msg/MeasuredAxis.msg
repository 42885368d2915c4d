# One axis measured by the car's accelerometer over a window (ISO 2631-1 time-domain metrics,
# ISO 8041-1 weighting filters), against the prediction for the same window.
# Units: m/s^2 for the vertical axis (Wk), rad/s^2 for roll and pitch (We); VDV in
# m/s^1.75 (rad/s^1.75), MSDV in m/s^1.5 (SI, REP 103).

# False when the window held no valid sample of this axis (absent, NaN or dropped); every
# measured value below is then NaN (never the previous window's).
bool present
# Samples of this axis the metrics counted.
uint32 sample_count

# Frequency-weighted r.m.s. over the window.
float64 weighted_rms
# Maximum transient vibration value: the largest 1 s running r.m.s. (linear integration).
float64 mtvv
# Vibration dose value over the window.
float64 vdv
# Motion sickness dose value (Wf), vertical only; NaN for roll and pitch.
float64 msdv
# Peak of the weighted signal over its r.m.s.
float64 crest_factor
# ISO 2631-1 6.3.3: MTVV / a_w (above 1.5) and VDV / (a_w T^(1/4)) (above 1.75) call for
# the additional method; additional_method_required says whether either does.
float64 mtvv_ratio
float64 vdv_ratio
bool additional_method_required

# The prediction for the window (time-weighted over the operating points it passed):
# expected value (independent wheel angles) and the worst case over all wheel angles.
float64 predicted_weighted_rms
float64 predicted_worst_case_weighted_rms
# weighted_rms / predicted_weighted_rms (NaN when either is missing).
float64 ratio
# weighted_rms above predicted_worst_case_weighted_rms by more than the node's margin.
bool above_bound
