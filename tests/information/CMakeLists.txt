csqmi_add_test_suite(test_information
  SOURCES test_beam_model.cpp test_beam_csqmi.cpp test_beam_mi.cpp test_action_information.cpp
          test_reward_surface.cpp test_api_edges.cpp
  LIBS csqmi::information)
target_include_directories(test_information PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
