add_library(ella_server
  src/admin_service.cc
  src/agent_registry_service.cc
  src/authorizer.cc
  src/calls_in_flight.cc
  src/episodic_memory_service.cc
  src/memory_server.cc
  src/proto_convert.cc
  src/semantic_convert.cc
  src/semantic_memory_service.cc
  src/spatial_convert.cc
  src/spatial_memory_service.cc
  src/status_mapping.cc)
add_library(ella::server ALIAS ella_server)
target_include_directories(ella_server PUBLIC include PRIVATE src)
target_compile_options(ella_server PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_server
  PUBLIC ella::memory_engine ella::proto absl::statusor
  PRIVATE gRPC::grpc++ gRPC::grpc++_reflection spdlog::spdlog)

# Tests check the proto conversion and status mapping directly.
add_library(ella_server_internal INTERFACE)
target_include_directories(ella_server_internal INTERFACE src)
target_link_libraries(ella_server_internal INTERFACE ella_server ella::proto)

add_executable(ella-memory-server src/main.cc)
target_compile_options(ella-memory-server PRIVATE ${ELLA_WARNINGS})
target_compile_definitions(ella-memory-server PRIVATE ELLA_VERSION="${PROJECT_VERSION}"
  ELLA_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
target_link_libraries(ella-memory-server PRIVATE ella::server spdlog::spdlog absl::flags absl::flags_program_name
  absl::flags_parse absl::flags_usage absl::flags_usage_internal absl::flags_config Threads::Threads)
ella_link_fast_malloc(ella-memory-server)
