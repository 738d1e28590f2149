# Analytic reference solutions (include/sphmix/verification/) against independent methods.
sphmix_add_test(test_verification SOURCES test_biot1d.cpp test_load_history.cpp test_mandel.cpp LABELS unit verification)
