# One log record, as nodes publish them on /rosout.

# Severity levels (those of Python's logging module and of rcutils).
uint8 DEBUG=10
uint8 INFO=20
uint8 WARN=30
uint8 ERROR=40
uint8 FATAL=50

# When the node produced the record.
builtin_interfaces/Time stamp
# The severity, one of the levels above.
uint8 level
# The logger's name.
string name
# The text.
string msg
# Source file, function and line the record was logged from.
string file
string function
uint32 line
