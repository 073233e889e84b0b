# Unit tests of the controller layer (no LCM bus): ctest names apps_<name>.

# The controller tests read the cooperative scenario's real params files,
# written here by landing.run.controller_params (never a hand-kept copy).
set(params_dir "${CMAKE_CURRENT_BINARY_DIR}/params")
# A scenario may extend another: any of them may change the cooperative one.
file(GLOB scenario_files CONFIGURE_DEPENDS "${CMAKE_SOURCE_DIR}/python/landing/scenarios/*.toml")
set(params_files "")
function(write_params name vehicle)  # ARGN: extra arguments, e.g. --set KEY=VALUE
  set(out "${params_dir}/${name}.params")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND "${CMAKE_COMMAND}" -E make_directory "${params_dir}"
    COMMAND "${CMAKE_COMMAND}" -E env "PYTHONPATH=${CMAKE_SOURCE_DIR}/python"
            "${LANDING_PYTHON}" -m landing.run.controller_params --scenario cooperative --vehicle ${vehicle}
            --out "${out}" ${ARGN}
    DEPENDS ${LANDING_PYTHON_SOURCES} ${scenario_files}
    COMMENT "landing.run.controller_params: ${name}.params"
    VERBATIM)
  set(params_files ${params_files} "${out}" PARENT_SCOPE)
endfunction()
write_params(uav uav)
write_params(usv usv)
# Ipopt stops after one iteration: every solve fails (Maximum_Iterations_Exceeded).
write_params(uav_max_iter_1 uav --set uav.ipopt.max_iter=1)
write_params(usv_max_iter_1 usv --set usv.ipopt.max_iter=1)
# The real-time iteration (its acados solver generated and built here, into the build tree).
write_params(uav_rti uav --set uav.solver=sqp_rti)
# The Calm strategy with the analytic and with the learned wave map.
write_params(usv_calm_known usv --set usv.strategy=calm --set usv.lambda_s=1e5)
write_params(usv_calm_learned usv --set usv.strategy=calm --set usv.lambda_s=1e5 --set wave_map=learned)
# ... with the learned tilt field (its problems recorded, to read the bound's kappa it solved with).
write_params(usv_calm_field usv --set usv.strategy=calm --set usv.lambda_s=4e6 --set wave_map=learned
             --set learning.model=field --set ocp.record_problems=true)
# Ride the Wave on a sea: the USV forecasts its deck's motion, and has no tilt term.
write_params(usv_sea_ride usv --set wave_model=sea --set usv.strategy=ride_the_wave)
add_custom_target(apps_test_params ALL DEPENDS ${params_files})

function(add_apps_test name)  # ARGN: libraries
  add_executable(apps_test_${name} test_${name}.cpp)
  target_include_directories(apps_test_${name} PRIVATE "${CMAKE_SOURCE_DIR}/cpp/tests")  # check.hpp
  target_link_libraries(apps_test_${name} PRIVATE ${ARGN})
  target_compile_options(apps_test_${name} PRIVATE -Wall -Wextra)
endfunction()

add_apps_test(params_file landing_controllers)
add_test(NAME apps_params_file COMMAND apps_test_params_file)

add_apps_test(landing_conditions landing_controllers)
add_test(NAME apps_landing_conditions COMMAND apps_test_landing_conditions)

add_apps_test(heave_fit landing_controllers)
add_test(NAME apps_heave_fit COMMAND apps_test_heave_fit)

add_apps_test(deck_tracker landing_controllers)
add_test(NAME apps_deck_tracker COMMAND apps_test_deck_tracker)

add_apps_test(descent_guard landing_controllers)
add_test(NAME apps_descent_guard COMMAND apps_test_descent_guard)

add_apps_test(lcm_translate landing_lcm_edge)
# lcm-gen's controller_status_t::decode() trips -Wmaybe-uninitialized once inlined here.
target_compile_options(apps_test_lcm_translate PRIVATE -Wno-maybe-uninitialized)
add_test(NAME apps_lcm_translate COMMAND apps_test_lcm_translate)

foreach(name controllers failure_policy)
  add_apps_test(${name} landing_controllers ocp_vehicles)
  add_dependencies(apps_test_${name} apps_test_params)
endforeach()
add_test(NAME apps_controllers COMMAND apps_test_controllers "${params_dir}/uav.params" "${params_dir}/usv.params"
                                       "${params_dir}/usv_calm_known.params" "${params_dir}/usv_calm_learned.params"
                                       "${params_dir}/usv_calm_field.params" "${params_dir}/usv_sea_ride.params")
add_test(NAME apps_failure_policy
         COMMAND apps_test_failure_policy "${params_dir}/uav.params" "${params_dir}/uav_max_iter_1.params"
                 "${params_dir}/usv_max_iter_1.params" "${params_dir}/uav_rti.params")

add_apps_test(deck_motion_forecast landing_controllers ocp_vehicles)
add_dependencies(apps_test_deck_motion_forecast apps_test_params)
add_test(NAME apps_deck_motion_forecast
         COMMAND apps_test_deck_motion_forecast "${CMAKE_SOURCE_DIR}/tests/data/sea_hull_motion.csv"
                 "${params_dir}/usv_sea_ride.params")
