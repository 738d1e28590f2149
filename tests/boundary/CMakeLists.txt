# Boundary handlers against physics: frictional contact on a plane, the servo plate, ghost walls
# and a drained plate at hydrostatic/geostatic rest, drainage through a porous plate, the
# tractions no-slip and free-slip walls carry.
sphmix_add_test(test_boundary_sliding SOURCES test_sliding_block.cpp LABELS physics boundary)
sphmix_add_test(test_boundary_servo SOURCES test_servo_plate.cpp LABELS physics boundary)
sphmix_add_test(test_boundary_rest SOURCES test_geostatic_rest.cpp LABELS physics boundary)
sphmix_add_test(test_boundary_drainage SOURCES test_drainage.cpp LABELS physics boundary)
sphmix_add_test(test_boundary_slip SOURCES test_noslip_walls.cpp LABELS physics boundary)
