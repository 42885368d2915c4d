# The control centre's view of the fleet (`metro_ride fleet`, key metro/fleet/summary):
# published on every change (coalesced) and at least once a second. Units are SI (REP 103).
# Cars are named `<line>/<car_id>`. The worst comfort, highest A(8) and alarms are taken over
# the online cars only: an offline car's last values are not a current state.

# When the summary was made (the control centre's wall clock).
builtin_interfaces/Time stamp
# Cars with their liveliness token present, and cars seen before whose token is gone.
uint32 cars_online
uint32 cars_offline

# The highest comfort_class of the online cars (FleetCar.COMFORT_UNKNOWN when none has one),
# its wording, and the car (the first in name order on a tie; empty when none).
uint8 worst_comfort_class
string worst_comfort_label
string worst_comfort_car
# The highest A(8) of the online cars, m/s^2 (NaN when none), and the car (empty when none).
float64 highest_a8
string highest_a8_car
# Online cars in alarm (FleetCar.in_alarm), their number and names in name order.
uint32 cars_in_alarm
string[] alarm_cars

# Every car seen, in name order.
FleetCar[] cars
