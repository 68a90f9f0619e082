# csqmi::io tests. Oracles: PCL (PCD/PLY reading, in test_pcd_pcl.cpp only, since PCL headers
# are slow to compile), liboctomap (.bt/.ot/.graph) and libpng (PNG decoding).
csqmi_add_test_suite(test_io
  SOURCES test_pcd.cpp test_pcd_errors.cpp test_pcd_pcl.cpp test_sequence.cpp
          test_map_export.cpp test_image.cpp test_read_reuse.cpp
  LIBS csqmi::io csqmi::mapping ${PCL_LIBRARIES} octomap PNG::PNG)
target_include_directories(test_io SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
