# The controller processes: solver core + vehicle logic (no LCM), the LCM edge,
# and two thin executables.

# The settings structs and their strict readers, from the tables of
# landing.run.settings (rewritten only when their text changes).
set(settings_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
set(settings_header "${settings_dir}/landing/controller_settings.hpp")
add_custom_command(
  OUTPUT "${settings_dir}/settings.stamp"
  BYPRODUCTS "${settings_header}"
  COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${CMAKE_SOURCE_DIR}/python"
          "${LANDING_PYTHON}" -m landing.run.settings --cpp-header "${settings_header}"
  COMMAND "${CMAKE_COMMAND}" -E touch "${settings_dir}/settings.stamp"
  DEPENDS ${LANDING_PYTHON_SOURCES}
  COMMENT "landing.run.settings -> landing/controller_settings.hpp"
  VERBATIM)

add_library(landing_controllers STATIC
  deck_tracker.cpp
  descent_guard.cpp
  deck_motion_forecast.cpp
  heave_fit.cpp
  landing_conditions.cpp
  mpc_controller.cpp
  params_file.cpp
  settings_reader.cpp
  uav_controller.cpp
  usv_controller.cpp
  "${settings_dir}/settings.stamp")
target_include_directories(landing_controllers PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}" "${settings_dir}")
# ocp_shared for the generated headers: each OCP's entries and names, and those they share
target_link_libraries(landing_controllers PUBLIC landing_ocp landing_channels ocp_shared)
target_compile_options(landing_controllers PRIVATE -Wall -Wextra)

add_library(landing_lcm_edge STATIC lcm_translate.cpp)
target_include_directories(landing_lcm_edge PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(landing_lcm_edge PUBLIC landing_msgs_cpp)
# Same std::string ABI as the Ipopt-facing code it is linked with.
target_compile_definitions(landing_lcm_edge PUBLIC _GLIBCXX_USE_CXX11_ABI=0)

foreach(vehicle IN LISTS LANDING_VEHICLES)
  add_executable(${vehicle}_mpc ${vehicle}_main.cpp)
  target_link_libraries(${vehicle}_mpc PRIVATE landing_controllers landing_lcm_edge ocp_${vehicle})
  target_compile_options(${vehicle}_mpc PRIVATE -Wall -Wextra)
  # paths.controller_binary() expects build/cpp/<vehicle>_mpc
  set_target_properties(${vehicle}_mpc PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/cpp")
endforeach()

add_executable(landing_logger landing_logger.cpp)
target_link_libraries(landing_logger PRIVATE landing_msgs_cpp)  # and so LCM
target_compile_options(landing_logger PRIVATE -Wall -Wextra)
set_target_properties(landing_logger PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/cpp")

add_subdirectory(tests)
add_subdirectory(tools)
