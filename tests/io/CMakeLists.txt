# Output writers: AtomicFile, CsvWriter, write_vtu and PvdSeries. The tests write into scratch
# directories under the system temp directory and remove them afterwards.
sphmix_add_test(test_io SOURCES test_atomic_file.cpp test_csv.cpp test_vtu.cpp LABELS unit)
