find_package(OpenMP REQUIRED COMPONENTS CXX)  # the reward surface's rows (built into g++)
csqmi_add_module(NAME information
  SOURCES src/sensor_model.cpp src/beam_model.cpp src/beam_csqmi.cpp src/beam_mi.cpp
          src/beam_caster.cpp src/action_information.cpp
          src/reward_surface.cpp
  PUBLIC_DEPS csqmi::mapping
  PRIVATE_DEPS csqmi_internal OpenMP::OpenMP_CXX)
