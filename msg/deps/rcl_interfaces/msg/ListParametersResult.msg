# The names listed, and their distinct prefixes.
string[] names
string[] prefixes
