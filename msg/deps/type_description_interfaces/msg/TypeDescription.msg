# A type with every type it refers to.

# The type itself.
IndividualTypeDescription type_description
# The types it refers to, directly or not, each once.
IndividualTypeDescription[] referenced_type_descriptions
