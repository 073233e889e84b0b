# lcm_echo: the C++ side of tests/test_lcm_cpp_python.py.
add_executable(lcm_echo lcm_echo.cpp)
target_link_libraries(lcm_echo PRIVATE landing_lcm_edge)
target_compile_options(lcm_echo PRIVATE -Wall -Wextra)
# The Python test looks for build/cpp/lcm_echo, beside the controllers.
set_target_properties(lcm_echo PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/cpp")
