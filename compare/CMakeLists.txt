# compare/invjac-compare-*.cpp: tools that run ViSP and invjac on the same
# frames and scenes in one process (built only when ViSP is found).
file(GLOB INVJAC_COMPARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB INVJAC_COMPARE_MAINS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/invjac-compare-*.cpp)
list(REMOVE_ITEM INVJAC_COMPARE_SOURCES ${INVJAC_COMPARE_MAINS})
foreach(src ${INVJAC_COMPARE_MAINS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} ${INVJAC_COMPARE_SOURCES})
  # ViSP headers are not ours: keep their warnings out of the strict set.
  target_include_directories(${name} SYSTEM PRIVATE ${VISP_INCLUDE_DIRS})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_link_libraries(${name} PRIVATE invjac::invjac ${VISP_LIBRARIES} CLI11::CLI11 nlohmann_json::nlohmann_json)
endforeach()
