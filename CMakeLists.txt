cmake_minimum_required(VERSION 3.16)
project(invjac VERSION 0.1.0 LANGUAGES CXX)

# Release by default: learning and tracking are numeric hot loops.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(INVJAC_BUILD_TESTS "Build the test suite" ON)
option(INVJAC_BUILD_APPS "Build the command-line apps" ON)
option(INVJAC_BUILD_BENCH "Build the benchmarks" ON)
option(INVJAC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(INVJAC_WERROR "Treat warnings as errors" OFF)
option(INVJAC_FUZZ "Build the libFuzzer targets (clang; implies the sanitizers)" OFF)
if(INVJAC_FUZZ)
  set(INVJAC_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

if(INVJAC_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio highgui video)
find_package(Ceres REQUIRED)
find_package(Threads REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

set(INVJAC_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2)
if(INVJAC_WERROR)
  list(APPEND INVJAC_WARNINGS -Werror)
endif()

# A shared libinvjac (BUILD_SHARED_LIBS=ON): the installed apps find it
# beside them (RPATH relative to their folder; the Python module sets its own).
if(BUILD_SHARED_LIBS AND NOT DEFINED CMAKE_INSTALL_RPATH)
  file(RELATIVE_PATH invjac_bin_to_lib "/p/${CMAKE_INSTALL_BINDIR}" "/p/${CMAKE_INSTALL_LIBDIR}")
  set(CMAKE_INSTALL_RPATH "$ORIGIN/${invjac_bin_to_lib}")
endif()

# One library; each module owns a folder under src/ and include/invjac/.
# Globbing (with CONFIGURE_DEPENDS) keeps module work independent of this file.
file(GLOB_RECURSE INVJAC_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(invjac ${INVJAC_SOURCES})
add_library(invjac::invjac ALIAS invjac)
target_include_directories(invjac PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Private headers shared between modules (src/<module>/*.hpp), never installed.
target_include_directories(invjac PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(invjac PRIVATE ${INVJAC_WARNINGS})
# Ceres is PRIVATE: no installed header includes it (a static library still
# passes it on to the link, hence find_dependency(Ceres) in the package config).
target_link_libraries(invjac
  PUBLIC Eigen3::Eigen ${OpenCV_LIBS} Threads::Threads
  nlohmann_json::nlohmann_json  # header-only; io/json.hpp and the toJson() summaries use it
  PRIVATE Ceres::ceres)
# OpenCV's imported targets carry no include dirs on some distributions.
target_include_directories(invjac SYSTEM PUBLIC $<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>)
target_compile_definitions(invjac PRIVATE INVJAC_VERSION="${PROJECT_VERSION}")
# The samplers' four- and eight-point kernels and the renderer's four-pixel
# filter give the portable paths' values to the bit only if neither side
# fuses a multiply and an add (as -march=native would allow); the AVX2
# kernels keep their helper names to themselves (out of unity batches).
set_source_files_properties(src/track/features.cpp src/track/avx2_kernels.cpp src/scene/view.cpp
  src/scene/view_avx2.cpp PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:GNU,Clang>:-ffp-contract=off>"
  SKIP_UNITY_BUILD_INCLUSION ON)

install(TARGETS invjac EXPORT invjacTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/invjac DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT invjacTargets NAMESPACE invjac:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/invjac)
configure_package_config_file(cmake/invjacConfig.cmake.in
  ${PROJECT_BINARY_DIR}/invjacConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/invjac)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/invjacConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/invjacConfig.cmake ${PROJECT_BINARY_DIR}/invjacConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/invjac)

# pkg-config: PREFIX/LIBDIR/pkgconfig/invjac.pc, relocatable (paths from
# ${pcfiledir}). Ceres is private to the library: a static libinvjac needs
# it on the consumer's link line (Libs), a shared one only for --static.
# -lceres, not Ceres::ceres's file: the linker takes the shared libceres,
# which brings its own dependencies (glog, SuiteSparse, BLAS, ...).
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
  set(INVJAC_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(INVJAC_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
else()
  string(REGEX REPLACE "[^/]+" ".." invjac_up "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
  set(INVJAC_PC_PREFIX "\${pcfiledir}/${invjac_up}")
  set(INVJAC_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
endif()
if(BUILD_SHARED_LIBS)
  set(invjac_pc_ceres "Libs.private: -lceres")
else()
  set(invjac_pc_ceres "Libs.private:")
  set(invjac_pc_static_libs " -lceres")
endif()
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/invjac.pc CONTENT "prefix=${INVJAC_PC_PREFIX}
libdir=${INVJAC_PC_LIBDIR}
includedir=\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}

Name: invjac
Description: Learned inverse Jacobians for template tracking and visual servoing
Version: ${PROJECT_VERSION}
Requires: opencv4 eigen3 nlohmann_json
Libs: -L\${libdir} -linvjac${invjac_pc_static_libs} -pthread
${invjac_pc_ceres}
Cflags: -I\${includedir} -std=c++17
")
install(FILES ${PROJECT_BINARY_DIR}/invjac.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(INVJAC_BUILD_APPS)
  find_package(CLI11 REQUIRED)
  add_subdirectory(apps)
endif()

if(INVJAC_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(INVJAC_FUZZ)
  add_subdirectory(fuzz)
endif()

# The Python package (python/): ON when pybind11 and NumPy are found for the
# system Python. Not under the sanitizers: an instrumented module cannot load
# into the uninstrumented interpreter without preloading the runtime.
option(INVJAC_BUILD_PYTHON "Build the Python package when pybind11 and NumPy are found" ON)
if(INVJAC_BUILD_PYTHON AND NOT INVJAC_SANITIZE)
  add_subdirectory(python)
endif()

# Side-by-side comparison with ViSP: built only when ViSP is installed
# (scripts/compare-visp.sh installs it); everything else builds without it.
# Before bench/: invjac-bench links the comparison library when it exists.
option(INVJAC_WITH_VISP "Build the ViSP comparison tool when ViSP is found" ON)
if(INVJAC_WITH_VISP AND INVJAC_BUILD_APPS)
  find_package(VISP QUIET)
  if(VISP_FOUND)
    message(STATUS "invjac: ViSP ${VISP_VERSION} found, building the comparison tool")
    add_subdirectory(compare)
  endif()
endif()

if(INVJAC_BUILD_BENCH)
  find_package(benchmark QUIET)
  add_subdirectory(bench)
endif()
