add_library(ella_memory_engine
  src/agent_registry.cc
  src/candidate_set.cc
  src/engine.cc
  src/episodic_store.cc
  src/event_reader.cc
  src/image_descriptor.cc
  src/key_codec.cc
  src/record_codec.cc
  src/reference_scorer.cc
  src/rocks_storage.cc
  src/text_embedder.cc
  src/validation.cc)
add_library(ella::memory_engine ALIAS ella_memory_engine)
target_include_directories(ella_memory_engine
  PUBLIC include
  PRIVATE src)
target_compile_options(ella_memory_engine PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_memory_engine
  PUBLIC absl::status absl::statusor absl::strings
  PRIVATE ella_storage_proto RocksDB::rocksdb-shared OpenCVLite::OpenCVLite Threads::Threads)

# Tests reach the internals (key codec, storage) through this interface target.
add_library(ella_memory_engine_internal INTERFACE)
target_include_directories(ella_memory_engine_internal INTERFACE src)
target_link_libraries(ella_memory_engine_internal INTERFACE
  ella_memory_engine ella_storage_proto RocksDB::rocksdb-shared)
