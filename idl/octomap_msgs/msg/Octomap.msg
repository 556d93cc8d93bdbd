# A 3D map in binary format, as an OctoMap octree (octomap_msgs/Octomap).

std_msgs/Header header
# True if this is a binary occupancy map (OcTree::writeBinary), false for a full map.
bool binary
# Class id of the contained octree, e.g. OcTree.
string id
# Voxel edge length, metres.
float64 resolution
# The serialized octree.
int8[] data
