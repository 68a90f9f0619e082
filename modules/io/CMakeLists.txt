# csqmi::io: PCD sequences, TUM trajectories, OctoMap .graph/.bt, PLY/PCD export, PNG images.
# octomap, libpng and zlib are private (shared library): consumers need only csqmi::mapping.
# PCL is deliberately absent: the PCD reader is self-contained and PCL is only a test oracle.
csqmi_add_module(NAME io
  SOURCES src/io_detail.cpp src/lzf.cpp src/pcd.cpp src/scan_graph.cpp src/sequence.cpp
          src/image.cpp src/map_export.cpp
  PUBLIC_DEPS csqmi::mapping
  PRIVATE_DEPS csqmi_internal octomap PNG::PNG ZLIB::ZLIB)
