cmake_minimum_required(VERSION 3.20)
project(cooperative_landing LANGUAGES C CXX)

# The project's Python environment provides casadi (code generator, Ipopt and
# its headers) and lcm (library, lcm-gen, lcm-logger, lcm-spy).
set(LANDING_PYTHON "${CMAKE_SOURCE_DIR}/.venv/bin/python" CACHE FILEPATH
    "Python of the project environment (make venv creates it)")
if(NOT EXISTS "${LANDING_PYTHON}")
  message(FATAL_ERROR "LANDING_PYTHON=${LANDING_PYTHON} does not exist: run `make venv` first")
endif()

execute_process(
  COMMAND "${LANDING_PYTHON}" -c "import casadi, os; print(os.path.dirname(casadi.__file__))"
  OUTPUT_VARIABLE CASADI_DIR OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _rc)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "casadi is not importable by ${LANDING_PYTHON}")
endif()
execute_process(
  COMMAND "${LANDING_PYTHON}" -c "import sysconfig; print(sysconfig.get_paths()['purelib'])"
  OUTPUT_VARIABLE LANDING_SITE_PACKAGES OUTPUT_STRIP_TRAILING_WHITESPACE)
message(STATUS "casadi: ${CASADI_DIR}")
message(STATUS "site-packages: ${LANDING_SITE_PACKAGES}")

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

enable_testing()

add_subdirectory(lcmtypes)
add_subdirectory(cpp)
