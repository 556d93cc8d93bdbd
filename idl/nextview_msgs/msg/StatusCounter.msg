# A named monotonic counter.

string name
uint64 value
