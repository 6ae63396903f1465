# The command-line checks shared by the apps and the timing apps of bench/ (cli_checks.hpp).
add_library(invjac_cli INTERFACE)
target_include_directories(invjac_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(invjac_cli INTERFACE CLI11::CLI11)
target_compile_definitions(invjac_cli INTERFACE INVJAC_VERSION="${PROJECT_VERSION}")  # --version

# Every apps/invjac-*.cpp is one command-line tool of the same name.
file(GLOB INVJAC_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/invjac-*.cpp)
foreach(src ${INVJAC_APP_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${INVJAC_WARNINGS})
  # Under the sanitizers the apps only parse command lines and call the
  # library: unoptimised, their CLI11 code compiles in half the time.
  if(INVJAC_SANITIZE)
    target_compile_options(${name} PRIVATE -O0)
  endif()
  target_link_libraries(${name} PRIVATE invjac::invjac invjac_cli nlohmann_json::nlohmann_json)
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endforeach()
