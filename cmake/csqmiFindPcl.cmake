# Finds PCL (common, io) for tests, benchmarks and users of csqmi/mapping/pcl_adapter.hpp.
# Debian 12 trap: VTK (pulled in by PCL) needs MPI::MPI_C to exist before find_package(PCL),
# and the project must enable C.
if(NOT TARGET MPI::MPI_C)
  find_package(MPI QUIET COMPONENTS C)
endif()
if(NOT PCL_FOUND)
  find_package(PCL 1.10 REQUIRED COMPONENTS common io)
endif()
