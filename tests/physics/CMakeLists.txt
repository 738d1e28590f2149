sphmix_add_test(test_materials SOURCES test_materials.cpp LABELS physics)
sphmix_add_test(test_mixture SOURCES test_mixture.cpp LABELS physics)
sphmix_add_test(test_artificial_stress SOURCES test_artificial_stress.cpp LABELS physics)
