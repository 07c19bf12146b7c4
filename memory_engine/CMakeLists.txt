# The engine in layers, one target each (memory_engine/README.md): core (storage, registry,
# validation) <- index (vector codes, kernels, search threads) <- the families (episodic,
# semantic, spatial) <- ella_memory_engine (the Engine and prompt context on top). A family
# links only what is below it, plus the public API of a family it uses (semantic uses the
# episodic store for EventsNaming; spatial uses the semantic store), so its internals stay its
# own: tests/engine/include_rules.cmake fails the build's tests when a file includes another
# family's private headers.

# No implicit fused multiply-adds: the exact search must reproduce the reference scorer's
# arithmetic bit for bit, whatever instructions a function is compiled for. No errno from sqrt
# (same results, but the loops over candidates can vectorise).
set(ELLA_ENGINE_OPTIONS ${ELLA_WARNINGS} -ffp-contract=off -fno-math-errno)

function(ella_engine_layer name)
  cmake_parse_arguments(LAYER "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} ${LAYER_SOURCES})
  # `include` holds the public headers; `src` the engine-internal ones ("core/...",
  # "episodic/..."), visible inside the engine only.
  target_include_directories(${name} PUBLIC include PRIVATE src)
  target_compile_options(${name} PRIVATE ${ELLA_ENGINE_OPTIONS})
  # The internal headers speak RocksDB and the storage records; consumers of the engine do not.
  target_link_libraries(${name} PUBLIC ${LAYER_PUBLIC_DEPS}
    PRIVATE ${LAYER_PRIVATE_DEPS} ella::base ella_storage_proto RocksDB::rocksdb-shared)
endfunction()

ella_engine_layer(ella_engine_core
  SOURCES src/core/access_tokens.cc src/core/agent_registry.cc src/core/key_codec.cc
    src/core/record_codec.cc src/core/rocks_storage.cc src/core/text_embedder.cc
    src/core/token_signing.cc src/core/validation.cc
  PUBLIC_DEPS absl::status absl::statusor absl::strings absl::synchronization ella::perception
  PRIVATE_DEPS OpenSSL::Crypto)

ella_engine_layer(ella_engine_index
  SOURCES src/index/code_kernels.cc src/index/code_kernels_vnni.cc src/index/search_pool.cc
    src/index/vector_code.cc
  PUBLIC_DEPS absl::status absl::synchronization Threads::Threads)

# The AVX-512 kernels include <immintrin.h> first, under a pragma that silences GCC 12's false
# uninitialised warnings from the header: in a unity batch another file would include it first.
set_source_files_properties(src/index/code_kernels_vnni.cc src/episodic/candidate_kernels_avx512.cc
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)

ella_engine_layer(ella_engine_episodic
  SOURCES src/episodic/approximate_search.cc src/episodic/candidate_kernels.cc
    src/episodic/candidate_kernels_avx512.cc src/episodic/candidate_set.cc
    src/episodic/episodic_store.cc src/episodic/event_index.cc src/episodic/event_reader.cc
    src/episodic/exact_search.cc src/episodic/reference_scorer.cc
    src/episodic/relevance_clusters.cc
  PUBLIC_DEPS ella_engine_core ella_engine_index)

ella_engine_layer(ella_engine_semantic
  SOURCES src/semantic/item_text.cc src/semantic/knowledge_search.cc src/semantic/name_key.cc
    src/semantic/seed_import.cc src/semantic/semantic_codec.cc src/semantic/semantic_graph.cc
    src/semantic/semantic_store.cc src/semantic/semantic_store_queries.cc
    src/semantic/semantic_support.cc src/semantic/semantic_writer.cc
  PUBLIC_DEPS ella_engine_core ella_engine_index ella_engine_episodic
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

ella_engine_layer(ella_engine_spatial
  SOURCES src/spatial/object_layer.cc src/spatial/occupancy_grid.cc src/spatial/occupancy_render.cc
    src/spatial/path_planner.cc src/spatial/region_layer.cc src/spatial/spatial_codec.cc
    src/spatial/spatial_store.cc src/spatial/spatial_store_queries.cc src/spatial/volume_grid.cc
    src/spatial/voxel_mask_set.cc
  PUBLIC_DEPS ella_engine_core ella_engine_semantic
  PRIVATE_DEPS OpenCVLite::OpenCVLite)

ella_engine_layer(ella_memory_engine
  SOURCES src/agent_archive.cc src/context.cc src/engine.cc
  PUBLIC_DEPS ella_engine_core ella_engine_episodic ella_engine_semantic ella_engine_spatial
  PRIVATE_DEPS ZLIB::ZLIB)
add_library(ella::memory_engine ALIAS ella_memory_engine)

# Tests reach the internals (key codec, storage) through this interface target.
add_library(ella_memory_engine_internal INTERFACE)
target_include_directories(ella_memory_engine_internal INTERFACE src)
target_link_libraries(ella_memory_engine_internal INTERFACE
  ella_memory_engine ella_storage_proto RocksDB::rocksdb-shared)
