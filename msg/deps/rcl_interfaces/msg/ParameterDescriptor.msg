# What `ros2 param describe` shows of a parameter.
string name
# A ParameterType constant.
uint8 type
string description
string additional_constraints
# True when it cannot change once the node runs.
bool read_only false
bool dynamic_typing false
# At most one range, for a double or an integer parameter.
FloatingPointRange[<=1] floating_point_range
IntegerRange[<=1] integer_range
