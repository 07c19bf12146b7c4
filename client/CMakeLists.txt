add_library(ella_client src/memory_client.cc src/shard_fanout.cc src/spatial_requests.cc)
add_library(ella::client ALIAS ella_client)
target_include_directories(ella_client PUBLIC include)
target_compile_options(ella_client PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_client PUBLIC ella::proto ella::perception gRPC::grpc++ absl::status
  absl::statusor)
