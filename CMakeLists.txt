cmake_minimum_required(VERSION 3.25)
project(ella_memory VERSION 0.1.0 LANGUAGES CXX)

# One module = one folder = one library target = one namespace (see DESIGN.md section 3).
option(ELLA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ELLA_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ELLA_FUZZ "Build the libFuzzer targets (clang only; ASan and UBSan included)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

# Warnings apply to our own code only; generated protobuf code is compiled without -Werror noise.
set(ELLA_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
# Clang checks the lock annotations (ABSL_GUARDED_BY and friends); a violation fails the build.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  list(APPEND ELLA_WARNINGS -Wthread-safety -Werror=thread-safety)
endif()

if(ELLA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(ELLA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(Threads REQUIRED)
find_package(Protobuf REQUIRED)  # module mode: Debian's protobuf ships no CMake config
find_package(gRPC CONFIG REQUIRED)
find_package(RocksDB CONFIG REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 and random bytes for access tokens
find_package(ZLIB REQUIRED)  # CRC-32 of agent archives
find_package(absl CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(OpenCVLite REQUIRED)  # cmake/FindOpenCVLite.cmake: core, imgproc, imgcodecs only
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# FAISS's exported target needs OpenMP::OpenMP_CXX, which its config does not find itself. The
# fuzz build (clang, no libomp here) compiles only what the fuzzers reach, which is not FAISS.
if(NOT ELLA_FUZZ)
  find_package(OpenMP REQUIRED)
  find_package(faiss CONFIG REQUIRED)
endif()
# cpp-httplib ships a pkg-config file only; its flags (OpenSSL, zlib, brotli support) must reach
# every file that includes httplib.h, which the imported target carries.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CppHttplib REQUIRED IMPORTED_TARGET cpp-httplib)
# jemalloc for the long-running processes (memory server, agent, simulator): glibc's malloc and
# free were a sixth of a community run's CPU (the server's requests are many small vectors).
# Not with the sanitizers, which bring their own allocator; without the package, glibc's.
if(NOT ELLA_SANITIZE AND NOT ELLA_FUZZ)
  find_library(ELLA_JEMALLOC_LIBRARY NAMES jemalloc)
endif()
function(ella_link_fast_malloc target)
  if(ELLA_JEMALLOC_LIBRARY)
    target_link_libraries(${target} PRIVATE ${ELLA_JEMALLOC_LIBRARY})
  endif()
endfunction()

add_subdirectory(base)
add_subdirectory(proto)
add_subdirectory(perception)
add_subdirectory(memory_engine)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(agent)
add_subdirectory(tools)
if(ELLA_FUZZ)
  add_subdirectory(fuzz)
endif()

if(ELLA_BUILD_TESTS)
  enable_testing()
  find_package(GTest CONFIG REQUIRED)
  add_subdirectory(tests)
endif()
