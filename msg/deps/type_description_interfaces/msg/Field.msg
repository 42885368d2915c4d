# One field of a type.

# The field's name.
string name
# Its type.
FieldType type
# Its default value as written in the definition; empty when it has none.
string default_value
