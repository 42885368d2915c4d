# One car of the fleet as the control centre (`metro_ride fleet`) sees it: the latest of its
# ride outputs received over the fleet link. Units are SI (REP 103).
# An offline car (its liveliness token gone) keeps its last values here with online = false;
# the summary's worst comfort, highest A(8) and alarms leave it out.

# The car's line and id, as in its keys `metro/<line>/<car_id>/...`
string line
string car_id
# True while its liveliness token `metro/<line>/<car_id>/alive` is present.
bool online

# comfort_class when no RideComfort has been received yet (comfort_label is then empty).
uint8 COMFORT_UNKNOWN=255
# The latest RideComfort's comfort_class (RideComfort's constants) and comfort_label.
uint8 comfort_class
string comfort_label
# The latest RideComfort's governing_weighted_rms, m/s^2 (NaN when none).
float64 a_w
# Train speed from the latest RideComfort or RideRms, m/s (NaN when none).
float64 speed
# Passenger load fraction from the latest RideComfort or RideRms (1.0 = rated; NaN when none).
float64 load_fraction
# The latest RideExposure's daily exposure A(8), m/s^2 (NaN when none).
float64 a8

# measured_status when no RideMeasured has been received yet.
uint8 MEASURED_UNKNOWN=255
# The latest RideMeasured's status (RideMeasured's constants).
uint8 measured_status
# True when the latest RideMeasured says DEFECT_SUSPECTED or the latest RideExposure says the
# EU limit value is reached; alarm_text says which (empty when not in alarm).
bool in_alarm
string alarm_text

# Source timestamp (attachment) of the latest sample received from the car, and when the
# control centre received it (its wall clock); zero when nothing has been received.
builtin_interfaces/Time last_source_stamp
builtin_interfaces/Time last_seen
# Samples the car put that never arrived: gaps in the attachments' per-key sequence numbers.
uint64 samples_missed
# Samples the link's recovery reported lost (zenoh-ext's sample-miss listener).
uint64 link_samples_missed
# Samples whose payload or attachment did not decode (dropped).
uint64 bad_payloads
