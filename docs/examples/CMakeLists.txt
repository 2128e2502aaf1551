# The user guide's C++ example, built so that it stays true (run by CTest).
add_executable(read_ecm_example read_ecm.cpp)
target_link_libraries(read_ecm_example PRIVATE tiled_ecm::io)
set_target_properties(read_ecm_example PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/docs)
