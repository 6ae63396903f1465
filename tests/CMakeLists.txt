include(GoogleTest)
# One test binary per module folder (tests/<module>/*.cpp), so module suites
# build and run independently.
file(GLOB INVJAC_TEST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${INVJAC_TEST_DIRS})
  if(IS_DIRECTORY ${dir} AND NOT dir MATCHES "/(common|consumer|data)$")
    get_filename_component(module ${dir} NAME)
    file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
    if(module STREQUAL "fuzz")  # the fuzz harnesses, replayed over the kept inputs
      list(APPEND srcs ${PROJECT_SOURCE_DIR}/fuzz/harnesses.cpp)
    endif()
    if(srcs)
      add_executable(test_${module} ${srcs})
      # The tests drive the library (built -O3 in Release); their own code
      # needs no more than -O1, which compiles a quarter faster.
      target_compile_options(test_${module} PRIVATE ${INVJAC_WARNINGS} -O1)
      target_link_libraries(test_${module} PRIVATE invjac::invjac GTest::gtest GTest::gtest_main
        nlohmann_json::nlohmann_json)
      # Private headers (src/<module>/*.hpp) are reachable from the tests only.
      target_include_directories(test_${module} PRIVATE ${PROJECT_SOURCE_DIR}/src)
      target_compile_definitions(test_${module} PRIVATE
        INVJAC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        INVJAC_BINARY_DIR="${PROJECT_BINARY_DIR}")
      gtest_discover_tests(test_${module} WORKING_DIRECTORY ${PROJECT_BINARY_DIR}
        DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
    endif()
  endif()
endforeach()

# tests/gui: invjac-track's --select and --show under a virtual display
# (pytest with the system Python; the test skips itself without Xvfb/xdotool).
# Not under the sanitizers: LeakSanitizer reports the X/Qt libraries' own
# allocations at exit, which says nothing about invjac.
if(INVJAC_BUILD_APPS AND NOT INVJAC_SANITIZE AND EXISTS /usr/bin/python3)
  execute_process(COMMAND /usr/bin/python3 -c "import pytest" RESULT_VARIABLE invjac_no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(invjac_no_pytest EQUAL 0)
    add_test(NAME gui.track_windows
             COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/gui/test_track_windows.py
             WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
    set_tests_properties(gui.track_windows PROPERTIES TIMEOUT 600 ENVIRONMENT
      "PYTHONDONTWRITEBYTECODE=1;INVJAC_SOURCE_DIR=${PROJECT_SOURCE_DIR};INVJAC_BINARY_DIR=${PROJECT_BINARY_DIR}")
  endif()
endif()
