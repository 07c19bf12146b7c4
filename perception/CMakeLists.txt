# Agent-side perception: RGB-D geometry, volume-grid integration, object candidates and the
# built-in image descriptor. Eigen and OpenCV; no gRPC, no storage.
add_library(ella_perception
  src/camera.cc
  src/image_descriptor.cc
  src/object_candidates.cc
  src/point_cloud.cc
  src/voxel_merge.cc
  src/volume_integrator.cc)
add_library(ella::perception ALIAS ella_perception)
target_include_directories(ella_perception PUBLIC include PRIVATE src)
target_compile_options(ella_perception PRIVATE ${ELLA_WARNINGS})
target_link_libraries(ella_perception
  PUBLIC ella::base absl::status absl::statusor absl::strings Eigen3::Eigen OpenCVLite::OpenCVLite)
