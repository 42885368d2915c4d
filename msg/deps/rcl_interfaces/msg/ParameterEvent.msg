# The parameters a node declared, changed or deleted at once, as nodes publish them on
# /parameter_events.

# When the change happened.
builtin_interfaces/Time stamp
# The fully qualified name of the node.
string node
Parameter[] new_parameters
Parameter[] changed_parameters
Parameter[] deleted_parameters
