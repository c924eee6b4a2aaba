# libs/body: ellipsoid geometry and gravity, rubble-pile packing, rigid-body dynamics, orbits (issue 5).
