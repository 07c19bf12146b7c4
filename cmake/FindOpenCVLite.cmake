# Finds the three OpenCV 4 modules Ella Memory uses (core, imgproc, imgcodecs) without Debian's
# libopencv-dev meta package, whose OpenCVConfig.cmake pulls in every OpenCV module.
# Defines the imported target OpenCVLite::OpenCVLite.
find_path(OpenCVLite_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4)
find_library(OpenCVLite_CORE opencv_core)
find_library(OpenCVLite_IMGPROC opencv_imgproc)
find_library(OpenCVLite_IMGCODECS opencv_imgcodecs)

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(OpenCVLite REQUIRED_VARS OpenCVLite_INCLUDE_DIR
                                  OpenCVLite_CORE OpenCVLite_IMGPROC OpenCVLite_IMGCODECS)

if(OpenCVLite_FOUND AND NOT TARGET OpenCVLite::OpenCVLite)
  add_library(OpenCVLite::OpenCVLite INTERFACE IMPORTED)
  set_target_properties(OpenCVLite::OpenCVLite PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${OpenCVLite_INCLUDE_DIR}"
    INTERFACE_LINK_LIBRARIES
      "${OpenCVLite_IMGCODECS};${OpenCVLite_IMGPROC};${OpenCVLite_CORE}")
endif()
