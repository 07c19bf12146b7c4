# What every module shares and nothing else: header-only, namespace-free macros and helpers.
add_library(ella_base INTERFACE)
add_library(ella::base ALIAS ella_base)
target_include_directories(ella_base INTERFACE include)
target_link_libraries(ella_base INTERFACE absl::status absl::statusor absl::synchronization)
