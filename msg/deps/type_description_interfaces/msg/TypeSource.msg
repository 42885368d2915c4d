# The source a type was defined in.

# The type's name, pkg/msg/Type.
string type_name
# The kind of source: "msg", "srv", "idl", ...; "implicit" for the parts of a service or action,
# whose text is their parent's.
string encoding
# The source text; empty for "implicit".
string raw_file_contents
