# Whether a set was accepted, and why not.
bool successful
string reason
