# libFuzzer targets (clang-14, -DELLA_FUZZ=ON; every library of the tree is built with
# -fsanitize=fuzzer-no-link,address,undefined). scripts/test.sh runs each for a bounded number
# of inputs; the README shows a long run.
add_executable(request_fuzzer request_fuzzer.cc)
target_link_libraries(request_fuzzer PRIVATE ella::server ella::proto gRPC::grpc++
  spdlog::spdlog)
target_link_options(request_fuzzer PRIVATE -fsanitize=fuzzer)

add_executable(image_fuzzer image_fuzzer.cc)
target_link_libraries(image_fuzzer PRIVATE ella::memory_engine)
target_link_options(image_fuzzer PRIVATE -fsanitize=fuzzer)
