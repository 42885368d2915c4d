# One type, without the types it refers to.

# The type's name, pkg/msg/Type (at most 255 characters, the DDS limit).
string<=255 type_name
# Its fields, in order.
Field[] fields
