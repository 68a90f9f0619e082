csqmi_add_test_suite(test_mapping SOURCES test_keys.cpp test_ray_traversal.cpp test_occupancy_map.cpp test_scan_integrator.cpp test_map_file.cpp test_map_stats.cpp LIBS csqmi::mapping)
