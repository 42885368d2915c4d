# Ride vibration measured on the car's floor accelerometer (/ride/measured/imu) over one
# window, against the prediction integrated over the operating points of that window.
# Units are SI (REP 103).

# stamp: the window's last accepted sample (the IMU's own clock); frame_id: the node's frame.
std_msgs/Header header

uint8 STATUS_OK=0             # measured within the predicted worst case (with the margin)
uint8 STATUS_NO_DATA=1        # no valid vertical sample in the window
uint8 STATUS_NO_PREDICTION=2  # no model evaluation during the window, or the car stood still
uint8 STATUS_ABOVE_BOUND=3    # above the worst case by more than the margin, for less than the hold time
uint8 STATUS_DEFECT_SUSPECTED=4  # above it for at least the hold time: a probable wheel or track defect
# One of the constants above, and a sentence saying it.
uint8 status
string status_text

# First to last accepted sample of the window, s; the accepted samples; the rate the
# weighting filters ran at, Hz (NaN while it is still being learnt).
float64 window_duration
uint32 sample_count
float64 sample_rate
# Samples dropped in the window: duplicate or out-of-order stamps, non-finite stamps.
uint32 dropped_count
# Gaps longer than the meter's limit (the filters restarted) and rate changes.
uint32 gap_count
uint32 rate_change_count

# Vertical (Wk), roll and pitch (We).
MeasuredAxis vertical
MeasuredAxis roll
MeasuredAxis pitch

# Point vibration total value of the measured weighted r.m.s. values (ISO 2631-1 8.2,
# roll 0.63 m/rad, pitch 0.40 m/rad; an absent rotation left out), m/s^2, and its ISO 2631-1
# Annex C class by the prediction's rule (RideComfort's constants) and wording.
float64 point_vibration_total_value
uint8 comfort_class
string comfort_label
# The same from the prediction for the window: expected and worst case, m/s^2.
float64 predicted_point_vibration_total_value
float64 predicted_worst_case_point_vibration_total_value
# point_vibration_total_value / predicted_point_vibration_total_value (NaN if missing).
float64 point_ratio

# Harmonics k of the wheel frequency whose measured vertical weighted line alone exceeds the
# predicted worst case of all wheel lines together (k = 1: unbalance or first-order
# out-of-roundness; empty when none does).
uint32[] excess_harmonics
# Mean wheel frequency over the window, Hz.
float64 wheel_frequency
