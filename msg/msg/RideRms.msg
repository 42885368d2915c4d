# R.m.s. accelerations of the car body at the operator point (SI, REP 103).

# stamp: time of the evaluation; frame_id: frame the values refer to.
std_msgs/Header header

# Vertical acceleration, m/s^2.
AxisRms vertical
# Roll angular acceleration (about +x), rad/s^2.
AxisRms roll
# Pitch angular acceleration (about +y, nose up), rad/s^2.
AxisRms pitch

# Point vibration total value of ISO 2631-1 (weighted totals combined with the rotational
# factors, roll 0.63 m/rad and pitch 0.40 m/rad), m/s^2.
float64 point_vibration_total_value
# The point vibration total value from the worst-case weighted totals (over all wheel
# angles), m/s^2.
float64 point_vibration_total_value_worst_case

# Train speed, m/s.
float64 speed
# Passenger load as a fraction of the rated passenger mass, dimensionless.
float64 load_fraction
# Wheel rotation frequency, Hz.
float64 wheel_frequency
