# Generated code: the public gRPC API (ella_proto) and the engine's private on-disk records
# (ella_storage_proto). protobuf_generate writes relative to this folder, hence this file.
set(ELLA_API_PROTOS
  ella/memory/v1/types.proto
  ella/memory/v1/agent_registry.proto
  ella/memory/v1/episodic_memory.proto
  ella/memory/v1/admin.proto
  ella/memory/v1/semantic_memory.proto
  ella/memory/v1/spatial_memory.proto
  grpc/health/v1/health.proto)

add_library(ella_proto ${ELLA_API_PROTOS})
add_library(ella::proto ALIAS ella_proto)
target_link_libraries(ella_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(ella_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET ella_proto LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR})
protobuf_generate(TARGET ella_proto LANGUAGE grpc GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR})

add_library(ella_storage_proto ella/memory/storage/records.proto)
target_link_libraries(ella_storage_proto PUBLIC protobuf::libprotobuf)
target_include_directories(ella_storage_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET ella_storage_proto LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR})

# Where other languages' clients find the unchanged API definitions.
set(ELLA_PROTO_DIR ${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")

# The simulator's protocol (ella-sim, tools/sim); independent of the memory API.
add_library(ella_sim_proto ella/sim/v1/simulator.proto)
add_library(ella::sim_proto ALIAS ella_sim_proto)
target_link_libraries(ella_sim_proto PUBLIC protobuf::libprotobuf gRPC::grpc++)
target_include_directories(ella_sim_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
protobuf_generate(TARGET ella_sim_proto LANGUAGE cpp IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR})
protobuf_generate(TARGET ella_sim_proto LANGUAGE grpc GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR})

# Generated code repeats file-level statics, so it never joins a unity build.
set_target_properties(ella_proto ella_storage_proto ella_sim_proto PROPERTIES UNITY_BUILD OFF)
