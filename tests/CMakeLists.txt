# GoogleTest suites mirroring the modules, plus loopback integration tests. Real RocksDB in temp
# dirs and real gRPC servers on ephemeral loopback ports throughout.
include(GoogleTest)

add_library(ella_test_support support/test_images.cc support/synthetic_world.cc
  support/spatial_helpers.cc)
target_include_directories(ella_test_support PUBLIC support)
target_link_libraries(ella_test_support PUBLIC ella::memory_engine GTest::gtest
  PRIVATE OpenCVLite::OpenCVLite)

add_executable(ella_engine_tests
  base/flat_key_index_test.cc
  engine/core/agent_archive_test.cc
  engine/core/agent_registry_test.cc
  engine/episodic/episodic_store_test.cc
  engine/episodic/candidate_kernels_test.cc
  engine/episodic/exact_search_test.cc
  engine/core/key_codec_test.cc
  engine/semantic/name_key_test.cc
  engine/spatial/object_layer_test.cc
  engine/spatial/occupancy_grid_test.cc
  engine/spatial/occupancy_render_test.cc
  engine/spatial/path_planner_test.cc
  engine/episodic/reference_scorer_test.cc
  engine/spatial/region_layer_test.cc
  engine/episodic/relevance_clusters_test.cc
  engine/semantic/semantic_store_test.cc
  engine/spatial/spatial_store_test.cc
  engine/spatial/volume_grid_test.cc
  engine/spatial/voxel_mask_set_test.cc
  engine/core/text_embedder_test.cc
  engine/index/search_pool_test.cc
  engine/index/vector_code_test.cc)
target_compile_options(ella_engine_tests PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_engine_tests PRIVATE ella_memory_engine_internal ella_test_support ZLIB::ZLIB
  OpenCVLite::OpenCVLite GTest::gtest_main)
gtest_discover_tests(ella_engine_tests DISCOVERY_TIMEOUT 60)

# No engine layer includes another family's internals (memory_engine/README.md).
add_test(NAME engine_include_rules
  COMMAND ${CMAKE_COMMAND} -DENGINE_DIR=${PROJECT_SOURCE_DIR}/memory_engine
    -P ${CMAKE_CURRENT_SOURCE_DIR}/engine/include_rules.cmake)

add_executable(ella_agent_tests
  agent/agent_test.cc
  agent/community_backbone_test.cc
  agent/day_plan_test.cc
  agent/fake_chat_server.cc
  agent/memory_views_test.cc
  agent/memory_writer_test.cc
  agent/openai_backbone_test.cc
  agent/perception_step_test.cc
  agent/rules_backbone_test.cc
  agent/rules_errands_test.cc
  agent/prompt_render_test.cc)
target_compile_options(ella_agent_tests PRIVATE ${ELLA_WARNINGS})
# httplib.h brings <resolv.h>, whose `_res` macro breaks Eigen's headers in a shared unity batch.
set_source_files_properties(agent/fake_chat_server.cc agent/openai_backbone_test.cc
  agent/community_backbone_test.cc PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_compile_definitions(ella_agent_tests PRIVATE
  ELLA_AGENT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/agent"
  ELLA_COMMUNITY_BIN="$<TARGET_FILE:ella-community>")
add_dependencies(ella_agent_tests ella-community)
target_include_directories(ella_agent_tests PRIVATE sim ${CMAKE_SOURCE_DIR}/tools/sim)
target_link_libraries(ella_agent_tests PRIVATE ella_agent_internal PkgConfig::CppHttplib
  ella_server_internal ella::client ella::sim ella_test_support absl::synchronization
  GTest::gtest_main)
gtest_discover_tests(ella_agent_tests DISCOVERY_TIMEOUT 60)

add_executable(ella_perception_tests
  perception/camera_test.cc
  perception/image_descriptor_test.cc
  perception/object_candidates_test.cc
  perception/volume_integrator_test.cc
  perception/voxel_merge_test.cc)
target_compile_options(ella_perception_tests PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_perception_tests PRIVATE ella::perception ella_test_support
  GTest::gtest_main)
gtest_discover_tests(ella_perception_tests DISCOVERY_TIMEOUT 60)

add_executable(ella_server_tests
  server/auth_test.cc
  server/signed_token_test.cc
  server/tls_test.cc
  server/proto_convert_test.cc
  server/semantic_memory_test.cc
  server/spatial_memory_test.cc
  server/server_integration_test.cc)
target_compile_options(ella_server_tests PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_server_tests PRIVATE ella_server_internal ella::client
  ella_test_support GTest::gtest_main)
gtest_discover_tests(ella_server_tests DISCOVERY_TIMEOUT 60)

find_program(ELLA_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

# Three shards behind Debian's nginx (scripts/setup-deps.sh installs nginx-light).
add_executable(ella_deploy_tests deploy/sharding_test.cc)
target_compile_options(ella_deploy_tests PRIVATE ${ELLA_WARNINGS})
target_compile_definitions(ella_deploy_tests PRIVATE
  ELLA_NGINX_TEMPLATE="${PROJECT_SOURCE_DIR}/docker/nginx/ella-shards.conf")
target_link_libraries(ella_deploy_tests PRIVATE ella_server_internal ella::client ella_bench
  ella_test_support absl::strings GTest::gtest_main)
gtest_discover_tests(ella_deploy_tests DISCOVERY_TIMEOUT 60)
# The compose file and Kubernetes manifests against each other and the code (no cluster needed).
add_test(NAME deploy_manifests_test
  COMMAND ${ELLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/deploy/manifests_test.py
    --root ${PROJECT_SOURCE_DIR})

add_executable(ella_tools_tests tools/args_test.cc tools/values_test.cc tools/event_input_test.cc
  tools/knowledge_input_test.cc tools/nearest_word_test.cc
  tools/graph_dot_test.cc
  tools/synthetic_town_test.cc
  tools/relevance_runner_test.cc)
target_compile_options(ella_tools_tests PRIVATE ${ELLA_WARNINGS})
target_compile_definitions(ella_tools_tests PRIVATE
  ELLA_RELEVANCE_SET="${CMAKE_CURRENT_SOURCE_DIR}/data/relevance/community_queries.jsonl")
target_link_libraries(ella_tools_tests PRIVATE ella::tools ella_bench ella_test_support
  GTest::gtest_main)
gtest_discover_tests(ella_tools_tests DISCOVERY_TIMEOUT 60)

# The unchanged proto compiled by another language's protoc plugin (Python grpcio): create an
# agent, add events, retrieve, check the ranking against the formula computed in Python, health,
# reflection, SIGTERM durability, and the README's ellactl walk-through.
add_test(NAME python_api_test
  COMMAND ${ELLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/python/api_test.py
    --server $<TARGET_FILE:ella-memory-server>
    --ellactl $<TARGET_FILE:ellactl>
    --sim $<TARGET_FILE:ella-sim>
    --proto-dir ${ELLA_PROTO_DIR}
    --protoc ${Protobuf_PROTOC_EXECUTABLE}
    --grpc-python-plugin $<TARGET_FILE:gRPC::grpc_python_plugin>)
set_tests_properties(python_api_test PROPERTIES TIMEOUT 300)

# ella-bench --quick proves the benchmark runs end to end and writes its three reports; it
# asserts nothing about speed.
add_test(NAME ella_bench_quick
  COMMAND ${CMAKE_COMMAND} -DBENCH=$<TARGET_FILE:ella-bench>
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ella-bench-quick -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/bench_quick.cmake)
set_tests_properties(ella_bench_quick PROPERTIES TIMEOUT 300)

# ella-cluster-bench trains both k-means on a small sample and prints both rows.
add_test(NAME ella_cluster_bench_quick COMMAND ella-cluster-bench --dims 32)
set_tests_properties(ella_cluster_bench_quick PROPERTIES TIMEOUT 120
  PASS_REGULAR_EXPRESSION "32 \\| engine[^\n]*\n[^\n]*32 \\| faiss::Clustering")

# ella-community end to end, through the smallest results table: a memory server, the simulator
# and 4 agent processes; checks the shape of the report, plots, maps and table only.
add_test(NAME ella_community_quick
  COMMAND ${CMAKE_COMMAND} -DCOMMUNITY=$<TARGET_FILE:ella-community>
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ella-community-quick
    -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/community_quick.cmake)
set_tests_properties(ella_community_quick PROPERTIES TIMEOUT 600)

# Each kernel path below the strongest through the same exactness tests (the default run uses
# the strongest the CPU has; a path the CPU lacks falls back to the one below it).
foreach(path portable avx2 avx-vnni)
  add_test(NAME exact_search_${path}_kernels
    COMMAND ella_engine_tests
      --gtest_filter=ExactSearchTest.*:VectorCodeTest.*:RelevanceClustersTest.*:SemanticStoreTest.*)
  set_tests_properties(exact_search_${path}_kernels PROPERTIES ENVIRONMENT ELLA_SIMD=${path})
endforeach()

# Crash consistency, short: a few SIGKILLs under load, each followed by a full verification of
# the recovered data against what was acknowledged (the long run is in the README).
add_test(NAME crashtest_short
  COMMAND ella-crashtest --server $<TARGET_FILE:ella-memory-server>
    --work-dir ${CMAKE_CURRENT_BINARY_DIR}/crashtest-short --cycles 3)
set_tests_properties(crashtest_short PROPERTIES TIMEOUT 300)

# ella-sim: town generation, world rules, rendering against analytic scenes, evaluations with
# scripted agents, and the protocol over loopback gRPC.
add_executable(ella_sim_tests
  sim/conversations_test.cc
  sim/perception_agreement_test.cc
  sim/renderer_test.cc
  sim/scenario_test.cc
  sim/simulation_test.cc
  sim/sim_service_test.cc
  sim/town_generator_test.cc
  sim/world_test.cc
  sim/world_state_test.cc)
target_compile_options(ella_sim_tests PRIVATE ${ELLA_WARNINGS})
target_include_directories(ella_sim_tests PRIVATE sim)
target_link_libraries(ella_sim_tests PRIVATE ella_sim ella::perception nlohmann_json::nlohmann_json
  GTest::gtest_main)
gtest_discover_tests(ella_sim_tests DISCOVERY_TIMEOUT 60)

# The simulator protocol from Python: the ViCo bridge's mapping of recorded dictionaries, its
# lockstep servicer, and a real ella-sim driven by grpcio.
add_test(NAME vico_bridge_test
  COMMAND ${ELLA_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/python/vico_bridge_test.py
    --ella-sim $<TARGET_FILE:ella-sim>
    --proto-dir ${ELLA_PROTO_DIR}
    --protoc ${Protobuf_PROTOC_EXECUTABLE}
    --grpc-python-plugin $<TARGET_FILE:gRPC::grpc_python_plugin>)
set_tests_properties(vico_bridge_test PROPERTIES TIMEOUT 300)

add_test(NAME ella_sim_cli
  COMMAND ${CMAKE_COMMAND} -DSIM=$<TARGET_FILE:ella-sim>
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/ella-sim-cli -P ${CMAKE_CURRENT_SOURCE_DIR}/tools/sim_cli.cmake)
set_tests_properties(ella_sim_cli PROPERTIES TIMEOUT 300)
