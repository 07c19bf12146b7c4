# What every command line shares: the argument parser, help words, "did you mean" suggestions.
add_library(ella_cli cli/args.cc cli/nearest_word.cc)
target_include_directories(ella_cli PUBLIC cli)
target_compile_options(ella_cli PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_cli PUBLIC absl::status absl::statusor absl::strings)

# Command-line tools built on client/: ellactl, ella-bench, ella-crashtest and the simulator.
add_library(ella_tools
  ellactl/admin_commands.cc
  ellactl/agent_commands.cc
  ellactl/event_commands.cc
  ellactl/event_input.cc
  ellactl/frame_input.cc
  ellactl/graph_command.cc
  ellactl/graph_dot.cc
  ellactl/knowledge_commands.cc
  ellactl/knowledge_input.cc
  ellactl/output.cc
  ellactl/retrieve_command.cc
  ellactl/spatial_commands.cc
  ellactl/usage_error.cc
  ellactl/values.cc)
add_library(ella::tools ALIAS ella_tools)
target_include_directories(ella_tools PUBLIC ellactl)
target_compile_options(ella_tools PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_tools PUBLIC ella_cli ella::client ella::proto absl::status absl::statusor
  absl::strings absl::str_format absl::time absl::cord
  PRIVATE nlohmann_json::nlohmann_json OpenCVLite::OpenCVLite)

add_executable(ellactl ellactl/main.cc)
target_compile_options(ellactl PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ellactl PRIVATE ella::tools)

# ella-bench: retrieval latency as memory grows (in-process and over loopback gRPC), beside a
# float32 baseline and FAISS indexes. Not in the fuzz build (clang there has no OpenMP for FAISS).
if(NOT ELLA_FUZZ)
  add_library(ella_bench bench/bandwidth.cc bench/bench_runner.cc bench/bench_util.cc
    bench/faiss_shortlist.cc bench/float_scan.cc bench/knowledge_runner.cc bench/load_runner.cc
    bench/relevance_runner.cc bench/report.cc bench/spatial_runner.cc bench/street_town.cc
    bench/synthetic_town.cc)
  target_include_directories(ella_bench PUBLIC bench)
  target_compile_options(ella_bench PRIVATE ${ELLA_WARNINGS})
  target_link_libraries(ella_bench PUBLIC ella::tools ella::server ella::client ella::proto
    PRIVATE OpenCVLite::OpenCVLite Eigen3::Eigen faiss)

  add_executable(ella-bench bench/main.cc)
  target_compile_options(ella-bench PRIVATE ${ELLA_WARNINGS})
  target_link_libraries(ella-bench PRIVATE ella_bench spdlog::spdlog)

  # ella-cluster-bench: the approximate mode's k-means beside faiss::Clustering (engine
  # internals, as the engine's tests see them).
  add_executable(ella-cluster-bench bench/cluster_bench.cc)
  target_compile_options(ella-cluster-bench PRIVATE ${ELLA_WARNINGS})
  target_link_libraries(ella-cluster-bench PRIVATE ella_memory_engine_internal faiss absl::strings)
endif()

# ella-crashtest: SIGKILL under load, restart, verify (tests run a few cycles; see README).
add_executable(ella-crashtest crashtest/main.cc crashtest/crash_model.cc
  crashtest/server_process.cc)
target_compile_options(ella-crashtest PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella-crashtest PRIVATE ella_cli ella::client ella::proto absl::strings
  Threads::Threads)
add_subdirectory(sim)

# ella-agent: one Ella agent per process (agent/).
add_executable(ella-agent agent/main.cc)
target_compile_options(ella-agent PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella-agent PRIVATE ella::agent ella_cli spdlog::spdlog
  nlohmann_json::nlohmann_json)
ella_link_fast_malloc(ella-agent)

# ella-community: the paper's experiment as one command (memory server, simulator, agents).
add_executable(ella-community community/main.cc community/child_process.cc
  community/community_plots.cc community/community_report.cc community/community_run.cc
  community/community_table.cc)
target_compile_options(ella-community PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella-community PRIVATE ella_sim_core ella::sim_proto ella::client ella_cli
  nlohmann_json::nlohmann_json gRPC::grpc++ OpenCVLite::OpenCVLite)
# It starts the other three: building it builds them.
add_dependencies(ella-community ella-agent ella-sim ella-memory-server)
