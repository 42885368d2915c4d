# What happened to a service request or response, for service introspection.

uint8 REQUEST_SENT = 0
uint8 REQUEST_RECEIVED = 1
uint8 RESPONSE_SENT = 2
uint8 RESPONSE_RECEIVED = 3

# One of the values above.
uint8 event_type
# When it happened.
builtin_interfaces/Time stamp
# The client's id (the 16 octets of its GID).
char[16] client_gid
# The request's sequence number at that client.
int64 sequence_number
