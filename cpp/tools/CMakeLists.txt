add_executable(ocp_tool ocp_tool.cpp problem_file.cpp)
target_include_directories(ocp_tool PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(ocp_tool PRIVATE ocp_vehicles)
target_compile_options(ocp_tool PRIVATE -Wall -Wextra)
