# The tiled_ecm binary (build/tiled_ecm).
add_executable(tiled_ecm
  cmd_build.cpp
  cmd_check.cpp
  cmd_gen.cpp
  cmd_path.cpp
  cmd_render.cpp
  main.cpp)
target_link_libraries(tiled_ecm PRIVATE tecm::pipeline tecm::backends tecm::check tecm::h5 tecm::io tecm::gen tecm::render tecm::query tecm::core TBB::tbb CLI11::CLI11
  nlohmann_json::nlohmann_json)
