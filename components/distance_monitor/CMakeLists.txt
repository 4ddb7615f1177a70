# distance_monitor: the arm's distance to the map's obstacles every cycle. The map arrives as
# OctoMap's binary stream and is read into voxels by the geometry library (OccupiedMap): the
# plugin needs no OctoMap.
selfmotion_add_plugin(distance_monitor SOURCES distance_monitor.cpp LIBRARIES selfmotion::geometry selfmotion::scene)
