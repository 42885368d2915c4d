# A key and its value.

string key
string value
