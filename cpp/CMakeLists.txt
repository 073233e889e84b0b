# The OCP solver core: generated per-vehicle OCP code, the generic Ipopt-based
# core, its tools and tests; the controller executables live in apps/.

# The vehicles as landing.ocp lists them (VEHICLES); a change there reconfigures.
execute_process(
  COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${CMAKE_SOURCE_DIR}/python"
          "${LANDING_PYTHON}" -c "from landing.ocp import VEHICLES; print(';'.join(VEHICLES))"
  OUTPUT_VARIABLE LANDING_VEHICLES OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/python/landing/ocp/__init__.py")
message(STATUS "vehicles: ${LANDING_VEHICLES}")

add_subdirectory(blas)

# Executables find libipopt (and its MUMPS) in the casadi wheel without LD_LIBRARY_PATH, and
# the reference BLAS's stand-in (blas/CMakeLists.txt) before the wheel's OpenBLAS.
# acados (the sqp_rti backend) as `make acados` installs it into the build tree.
set(ACADOS_DIR "${CMAKE_BINARY_DIR}/acados/acados/install")
if(NOT EXISTS "${ACADOS_DIR}/lib/libacados.so")
  message(FATAL_ERROR "acados is not in ${ACADOS_DIR}: run make acados (make build does)")
endif()
# acados's before the casadi wheel's: the wheel ships its own libhpipm and libblasfeo (BLASFEO for
# TARGET_GENERIC), which acados would otherwise load in place of its own (X64_INTEL_HASWELL).
set(CMAKE_BUILD_RPATH "${LANDING_BLAS_DIR};${ACADOS_DIR}/lib;${CASADI_DIR}")

add_library(landing_acados INTERFACE)
target_include_directories(landing_acados INTERFACE "${ACADOS_DIR}/include" "${ACADOS_DIR}/include/acados"
                           "${ACADOS_DIR}/include/blasfeo/include" "${ACADOS_DIR}/include/hpipm/include")
# The build rpath as DT_RPATH, which (unlike DT_RUNPATH) also serves libacados's own dependencies
# and the generated solver the controller opens.
target_link_libraries(landing_acados INTERFACE "${ACADOS_DIR}/lib/libacados.so" dl)
target_link_options(landing_acados INTERFACE "LINKER:--disable-new-dtags")

add_library(landing_ipopt SHARED IMPORTED)
set_target_properties(landing_ipopt PROPERTIES
  IMPORTED_LOCATION "${CASADI_DIR}/libipopt.so"
  INTERFACE_INCLUDE_DIRECTORIES "${CASADI_DIR}/include/coin-or"
  # The wheel's Ipopt passes std::string in the pre-C++11 libstdc++ ABI.
  INTERFACE_COMPILE_DEFINITIONS "_GLIBCXX_USE_CXX11_ABI=0")

# The generator imports the whole package (models, wave): any of it may change the code.
file(GLOB_RECURSE LANDING_PYTHON_SOURCES CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/python/landing/*.py")

foreach(vehicle IN LISTS LANDING_VEHICLES)
  set(out "${CMAKE_CURRENT_BINARY_DIR}/generated/${vehicle}")
  set(sources "${out}/${vehicle}_ocp.c")
  set(headers "${out}/${vehicle}_ocp.h")
  foreach(kind value derivatives hessian)
    list(APPEND sources "${out}/${vehicle}_ocp_${kind}.c")
    list(APPEND headers "${out}/${vehicle}_ocp_${kind}.h")
  endforeach()
  # The generator rewrites only changed files; the stamp records the run, so
  # an unchanged OCP is not recompiled.
  add_custom_command(
    OUTPUT "${out}/codegen.stamp"
    BYPRODUCTS ${sources} ${headers}
    COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${CMAKE_SOURCE_DIR}/python"
            "${LANDING_PYTHON}" -m landing.ocp.codegen --vehicle ${vehicle} --out "${out}"
    COMMAND "${CMAKE_COMMAND}" -E touch "${out}/codegen.stamp"
    DEPENDS ${LANDING_PYTHON_SOURCES}
    COMMENT "landing.ocp.codegen: ${vehicle} OCP"
    VERBATIM)
  add_library(ocp_${vehicle} STATIC ${sources} "${out}/codegen.stamp")
  target_include_directories(ocp_${vehicle} PUBLIC "${out}" "${CMAKE_CURRENT_SOURCE_DIR}/ocp")
  target_compile_options(ocp_${vehicle} PRIVATE -O2)
endforeach()

add_library(landing_ocp STATIC
  ocp/block_ldl.cpp
  ocp/block_ldl_solver.cpp
  ocp/generated_function.cpp
  ocp/ipopt_options.cpp
  ocp/memo_options_list.cpp
  ocp/ocp_instance.cpp
  ocp/ocp_problem.cpp
  ocp/ocp_solver.cpp
  ocp/primal_dual.cpp
  ocp/shooting_nlp.cpp
  ocp/sparsity.cpp
  ocp/sqp_rti_solver.cpp)
target_include_directories(landing_ocp PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/ocp")
# The stand-in first, kept though no symbol of it is used (blas/CMakeLists.txt).
target_link_libraries(landing_ocp PUBLIC "-Wl,--push-state,--no-as-needed" landing_reference_blas
                      "-Wl,--pop-state" landing_ipopt landing_acados)
target_compile_options(landing_ocp PRIVATE -Wall -Wextra)

# The headers of code that serves every vehicle: the names their OCPs share, and
# the list of their descriptors.
set(shared_out "${CMAKE_CURRENT_BINARY_DIR}/generated/shared")
add_custom_command(
  OUTPUT "${shared_out}/codegen.stamp"
  BYPRODUCTS "${shared_out}/landing_ocp_names.h" "${shared_out}/landing_ocp_vehicles.h"
  COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${CMAKE_SOURCE_DIR}/python"
          "${LANDING_PYTHON}" -m landing.ocp.codegen_shared --out "${shared_out}"
  COMMAND "${CMAKE_COMMAND}" -E touch "${shared_out}/codegen.stamp"
  DEPENDS ${LANDING_PYTHON_SOURCES}
  COMMENT "landing.ocp.codegen_shared: the vehicles' shared names and list"
  VERBATIM)
add_custom_target(ocp_shared_codegen DEPENDS "${shared_out}/codegen.stamp")
list(TRANSFORM LANDING_VEHICLES PREPEND ocp_ OUTPUT_VARIABLE vehicle_libraries)
add_library(ocp_shared INTERFACE)
target_include_directories(ocp_shared INTERFACE "${shared_out}")
target_link_libraries(ocp_shared INTERFACE ${vehicle_libraries})
add_dependencies(ocp_shared ocp_shared_codegen)

# Every vehicle by name, for the tools and tests.
add_library(ocp_vehicles STATIC ocp/vehicles.cpp)
target_link_libraries(ocp_vehicles PUBLIC landing_ocp ocp_shared)

add_subdirectory(tools)
add_subdirectory(tests)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/apps/CMakeLists.txt")
  add_subdirectory(apps)
endif()
