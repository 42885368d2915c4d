# EN 12299 ride comfort of the car's floor accelerometer (/ride/measured/imu), once a second:
# the continuous comfort C_Cx, C_Cy, C_Cz, the latest completed 5-minute zone's mean comfort
# N_MV (standard method) and the values predicted at the latest evaluation. Units are SI
# (REP 103 body frame: x forward, y left, z up). Definitions: docs/en12299.md.
# An axis the IMU does not give has its flag false and its value NaN: never 0.

# stamp: the end of the 1 s block that closed this reading (the IMU's own clock);
# frame_id: the node's frame.
std_msgs/Header header

# Continuous comfort: the rms over the last 5 s of the weighted acceleration, m/s^2
# (Wd on x and y, Wb on z; gravity removed by the weighting).
bool c_cx_present
float64 c_cx
bool c_cy_present
float64 c_cy
bool c_cz_present
float64 c_cz

uint8 ZONE_NONE_YET=0       # no zone completed yet since the start (or since a gap, a rate change)
uint8 ZONE_N_MV=1           # all three axes present: n_mv and its scale are given
uint8 ZONE_N_MV_NOT_GIVEN=2 # an axis absent: n_mv is NaN, n_mv_lower_bound is given
# The latest completed zone: 60 non-overlapping 5 s values.
uint8 zone_status
# The zone's first block's start and last block's end (IMU clock); zero with ZONE_NONE_YET.
builtin_interfaces/Time zone_start
builtin_interfaces/Time zone_end
# a_XP95, a_YP95, a_ZP95: each axis's 95th percentile of the zone's 5 s values, m/s^2.
bool a_xp95_present
float64 a_xp95
bool a_yp95_present
float64 a_yp95
bool a_zp95_present
float64 a_zp95
# N_MV = 6 sqrt(a_XP95^2 + a_YP95^2 + a_ZP95^2), dimensionless (NaN unless ZONE_N_MV).
float64 n_mv
uint8 SCALE_NONE=0                # no N_MV
uint8 SCALE_VERY_COMFORTABLE=1    # N < 1
uint8 SCALE_COMFORTABLE=2         # 1 <= N < 2
uint8 SCALE_MEDIUM=3              # 2 <= N < 4
uint8 SCALE_UNCOMFORTABLE=4       # 4 <= N < 5
uint8 SCALE_VERY_UNCOMFORTABLE=5  # N >= 5
uint8 n_mv_scale
# EN 12299's words for the scale (very comfortable, comfortable, ...); empty with SCALE_NONE.
string n_mv_scale_words
# With ZONE_N_MV_NOT_GIVEN: 6 sqrt(sum over the axes present); N_MV is at least this. NaN otherwise.
float64 n_mv_lower_bound

uint8 PREDICTION_NONE=0          # no evaluation yet, or it failed
uint8 PREDICTION_GIVEN=1         # predicted at the latest evaluation's operating point
uint8 PREDICTION_NOT_IN_MODEL=2  # the model has no such axis (its car body: vertical, roll, pitch)
uint8 predicted_x_status
uint8 predicted_y_status
uint8 predicted_z_status
# Vertical, with PREDICTION_GIVEN: the expected C_Cz and the 95th percentile of the 5 s values
# (a_ZP95 of a long stationary record), m/s^2; NaN otherwise.
float64 predicted_c_cz
float64 predicted_a_zp95
