# ella-sim: the built-in community simulator (namespace ella::sim). The town, world, renderer,
# lockstep and evaluations are plain C++ (ella_sim_core); gRPC only in sim_service and runner.
add_library(ella_sim_core
  conversations.cc
  frame_files.cc
  lockstep.cc
  renderer.cc
  scenario.cc
  scripted_agent.cc
  simulation.cc
  town.cc
  town_generator.cc
  town_map.cc
  town_names.cc
  walk_grid.cc
  world.cc
  world_state.cc)
add_library(ella::sim_core ALIAS ella_sim_core)
target_include_directories(ella_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(ella_sim_core PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_sim_core PUBLIC ella::base absl::status absl::statusor absl::strings
  absl::str_format absl::time Threads::Threads nlohmann_json::nlohmann_json
  PRIVATE OpenCVLite::OpenCVLite)

add_library(ella_sim sim_service.cc runner.cc)
add_library(ella::sim ALIAS ella_sim)
target_compile_options(ella_sim PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_sim PUBLIC ella_sim_core ella::sim_proto gRPC::grpc++)

add_executable(ella-sim main.cc)
target_compile_options(ella-sim PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella-sim PRIVATE ella_sim ella_cli)
ella_link_fast_malloc(ella-sim)
