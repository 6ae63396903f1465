# VISPConfig.cmake (found by the top-level find_package(VISP)) appends
# -fopenmp to CMAKE_CXX_FLAGS of the top directory, which would compile the
# invjac library itself with OpenMP (Eigen then threads its products, and
# apps that do not link libgomp fail to link). Undo it for the parent
# directory; the comparison tools below keep ViSP's flags and link its libraries.
set(INVJAC_FLAGS_WITHOUT_VISP "${CMAKE_CXX_FLAGS}")
string(REPLACE "-fopenmp" "" INVJAC_FLAGS_WITHOUT_VISP "${INVJAC_FLAGS_WITHOUT_VISP}")
set(CMAKE_CXX_FLAGS "${INVJAC_FLAGS_WITHOUT_VISP}" PARENT_SCOPE)

# compare/invjac-compare-*.cpp: tools that run ViSP and invjac on the same
# frames and scenes in one process (built only when ViSP is found). The
# adapters are compiled once, into a static library the tools and the test share.
file(GLOB INVJAC_COMPARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB INVJAC_COMPARE_MAINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/invjac-compare-*.cpp)
list(REMOVE_ITEM INVJAC_COMPARE_SOURCES ${INVJAC_COMPARE_MAINS})
add_library(invjac_compare STATIC ${INVJAC_COMPARE_SOURCES})
target_include_directories(invjac_compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# ViSP headers are not ours: keep their warnings out of the strict set.
target_include_directories(invjac_compare SYSTEM PUBLIC ${VISP_INCLUDE_DIRS})
target_compile_options(invjac_compare PRIVATE ${INVJAC_WARNINGS})
target_link_libraries(invjac_compare PUBLIC invjac::invjac ${VISP_LIBRARIES} nlohmann_json::nlohmann_json)
foreach(src ${INVJAC_COMPARE_MAINS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${INVJAC_WARNINGS})
  target_link_libraries(${name} PRIVATE invjac_compare invjac_cli)
  target_compile_definitions(${name} PRIVATE INVJAC_VERSION="${PROJECT_VERSION}")  # --version
endforeach()

# test_compare: the ViSP adapters (built with the tools, so only with ViSP).
if(INVJAC_BUILD_TESTS AND TARGET GTest::gtest)
  include(GoogleTest)
  file(GLOB INVJAC_COMPARE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
  add_executable(test_compare ${INVJAC_COMPARE_TESTS})
  target_compile_options(test_compare PRIVATE ${INVJAC_WARNINGS})
  target_link_libraries(test_compare PRIVATE invjac_compare GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_compare PRIVATE INVJAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(test_compare WORKING_DIRECTORY ${PROJECT_BINARY_DIR} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()
