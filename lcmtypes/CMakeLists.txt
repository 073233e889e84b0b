# LCM message types (package landing_msgs) and the channel table, generated into
# the build tree: C++ headers (target landing_msgs_cpp), the Python package that
# landing.bus.messages imports, and a jar of Java classes for lcm-spy.

list(APPEND CMAKE_PREFIX_PATH "${LANDING_SITE_PACKAGES}")
find_package(lcm REQUIRED)

set(LCMGEN_DIR "${CMAKE_BINARY_DIR}/lcmgen")
# One struct per file, named after it: the file names give the outputs.
file(GLOB LCM_FILES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.lcm")
set(cpp_headers "")
set(python_sources "${LCMGEN_DIR}/python/landing_msgs/__init__.py")
set(java_sources "")
foreach(lcm_file IN LISTS LCM_FILES)
  get_filename_component(type "${lcm_file}" NAME_WE)
  list(APPEND cpp_headers "${LCMGEN_DIR}/cpp/landing_msgs/${type}.hpp")
  list(APPEND python_sources "${LCMGEN_DIR}/python/landing_msgs/${type}.py")
  list(APPEND java_sources "${LCMGEN_DIR}/java/landing_msgs/${type}.java")
endforeach()

# Wiping the old output first keeps removed types out of the package and the
# jar (lcm-gen only adds to an existing __init__.py).
add_custom_command(
  OUTPUT ${cpp_headers} ${python_sources} ${java_sources}
  COMMAND "${CMAKE_COMMAND}" -E rm -rf
          "${LCMGEN_DIR}/cpp/landing_msgs" "${LCMGEN_DIR}/python/landing_msgs" "${LCMGEN_DIR}/java/landing_msgs"
  COMMAND lcm-gen
          --cpp --cpp-std=c++11 --cpp-hpath "${LCMGEN_DIR}/cpp"
          --python --ppath "${LCMGEN_DIR}/python"
          --java --jpath "${LCMGEN_DIR}/java"
          ${LCM_FILES}
  DEPENDS ${LCM_FILES} "$<TARGET_FILE:lcm-gen>"
  COMMENT "lcm-gen: C++, Python and Java for landing_msgs"
  VERBATIM)

# landing.bus.channels rewrites the header only when its text changes (so the
# controllers are not recompiled needlessly); the stamp records the run.
set(channels_header "${LCMGEN_DIR}/cpp/landing/channels.hpp")
set(channels_stamp "${CMAKE_CURRENT_BINARY_DIR}/channels.stamp")
add_custom_command(
  OUTPUT "${channels_stamp}"
  BYPRODUCTS "${channels_header}"
  COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${CMAKE_SOURCE_DIR}/python"
          "${LANDING_PYTHON}" -m landing.bus.channels --cpp-header "${channels_header}"
  COMMAND "${CMAKE_COMMAND}" -E touch "${channels_stamp}"
  DEPENDS "${CMAKE_SOURCE_DIR}/python/landing/bus/channels.py"
  COMMENT "landing.bus.channels -> landing/channels.hpp"
  VERBATIM)

# The one target that owns the generated files; everything else depends on it
# so that parallel builds never run the generators twice.
add_custom_target(landing_msgs_generate ALL
  DEPENDS ${cpp_headers} ${python_sources} ${java_sources} "${channels_stamp}")

# The channel table and the bus's rejection reasons and bounds (landing/channels.hpp),
# for code that knows nothing else of LCM.
add_library(landing_channels INTERFACE)
target_include_directories(landing_channels INTERFACE "${LCMGEN_DIR}/cpp")
add_dependencies(landing_channels landing_msgs_generate)

add_library(landing_msgs_cpp INTERFACE)
target_link_libraries(landing_msgs_cpp INTERFACE landing_channels lcm)

# Only lcm-spy needs the jar, so a missing JDK is not an error.
find_package(Java COMPONENTS Development)
if(Java_FOUND)
  include(UseJava)
  add_jar(landing_msgs_java
    SOURCES ${java_sources}
    INCLUDE_JARS lcm-java
    OUTPUT_NAME landing_msgs
    OUTPUT_DIR "${CMAKE_BINARY_DIR}")
  add_dependencies(landing_msgs_java landing_msgs_generate)
else()
  message(WARNING "No JDK (javac) found: skipping landing_msgs.jar, which only lcm-spy needs")
endif()
