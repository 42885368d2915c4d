# Which tyre: each tyre's out-of-roundness and rolling radius from the order-tracked IMUs
# (the floor and, when fitted, the bogies), every tyres.period_s of IMU stamps once enough
# revolutions of the nominal wheel are kept. Units are SI (m; ratios dimensionless).
# Method, tests and limits: docs/tyres.md.

# stamp: the latest IMU stamp when the estimate was made (the IMU's own clock);
# frame_id: the node's frame.
std_msgs/Header header

# Revolutions of the nominal wheel in the estimate (the last tyres.span_s of motion above
# tyres.min_speed_m_per_s), and the phase-continuous pieces they form (a silent speed feed
# ends a piece).
uint32 revolutions
uint32 pieces
# 1/M of the longest piece: rolling radii whose relative difference is below this share a line.
float64 resolution
# The IMU sites the estimate used, from floor, bogie_front, bogie_rear.
string[] sites
# The lines found.
uint32 line_count

# The eight tyres, in the model's wheel order (axle 1 left, axle 1 right, ..., axle 4 right).
RideTyre[] tyres
# Index in tyres of the tyre with the largest harmonic-2 ratio among those seen; -1 when none.
int32 worst_tyre
