# One bin of a class histogram.

# Object class, an index into the object database.
uint16 class_id
# P(class), in [0, 1].
float32 probability
