csqmi_add_test_suite(test_mapping
  SOURCES test_keys.cpp test_ray_traversal.cpp test_occupancy_map.cpp test_scan_integrator.cpp
          test_map_file.cpp test_map_stats.cpp test_pcl_adapter.cpp
          test_map_seams.cpp
          test_occupancy_fast.cpp test_block_api.cpp
          test_api_edges.cpp
  LIBS csqmi::mapping ${PCL_LIBRARIES})
target_include_directories(test_mapping SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})

# Agreement with liboctomap (the oracle) on real frames: needs the PCD reader of csqmi::io.
if(TARGET csqmi::io AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_octomap_agreement.cpp)
  csqmi_add_test_suite(test_mapping_octomap SOURCES test_octomap_agreement.cpp
    LIBS csqmi::mapping csqmi::io octomap)
endif()
