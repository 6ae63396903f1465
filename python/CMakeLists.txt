# The Python package `invjac` (pybind11): python/invjac/__init__.py plus the
# compiled _invjac module, laid out in BUILD/python/invjac so that
# PYTHONPATH=BUILD/python imports it from the build tree, and installed into
# PREFIX/${INVJAC_PYTHON_INSTALL_DIR}/invjac by cmake --install.
#
# Built for the system Python (/usr/bin/python3, where Debian's python3-numpy
# and python3-pytest live) whatever python3 comes first on PATH; pass
# -DPython3_EXECUTABLE=... to build for another interpreter.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the bindings are built and tested for")
endif()
# pybind11's older CMake code reads PYTHON_EXECUTABLE: keep both on the same interpreter.
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy QUIET)
find_package(pybind11 2.6 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "invjac: Python bindings not built (they need pybind11, NumPy and the Python headers for "
                 "${Python3_EXECUTABLE}; scripts/install-deps.sh installs them)")
  return()
endif()
message(STATUS "invjac: Python bindings for ${Python3_EXECUTABLE} (Python ${Python3_VERSION}, pybind11 ${pybind11_VERSION})")

set(INVJAC_PYTHON_BUILD_DIR ${PROJECT_BINARY_DIR}/python/invjac)
file(GLOB INVJAC_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
# NO_EXTRAS: no link-time optimisation of the whole library into the module
# (minutes of linking for nothing: the hot loops are in libinvjac already).
pybind11_add_module(_invjac MODULE NO_EXTRAS ${INVJAC_PYTHON_SOURCES})
set_target_properties(_invjac PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${INVJAC_PYTHON_BUILD_DIR}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
# pybind11's numpy.h trips -Wnull-dereference once inlined (a flow warning the
# system-header exemption does not cover).
target_compile_options(_invjac PRIVATE ${INVJAC_WARNINGS} -Wno-null-dereference)
target_compile_definitions(_invjac PRIVATE INVJAC_VERSION="${PROJECT_VERSION}")
# Public headers only (include/invjac/): the bindings use the library as any user would.
target_link_libraries(_invjac PRIVATE invjac::invjac)
# The pure-Python part, the type stubs (.pyi, PEP 561's py.typed) beside it.
set(INVJAC_PYTHON_FILES invjac/__init__.py invjac/__init__.pyi invjac/_invjac.pyi invjac/py.typed)
foreach(f ${INVJAC_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${INVJAC_PYTHON_BUILD_DIR}/${name} COPYONLY)
endforeach()

set(INVJAC_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
    CACHE STRING "Where cmake --install puts the invjac package, relative to the prefix")
if(BUILD_SHARED_LIBS AND NOT IS_ABSOLUTE "${INVJAC_PYTHON_INSTALL_DIR}")
  # The installed module finds the installed libinvjac.so from its own folder.
  file(RELATIVE_PATH invjac_module_to_lib "/p/${INVJAC_PYTHON_INSTALL_DIR}/invjac" "/p/${CMAKE_INSTALL_LIBDIR}")
  set_target_properties(_invjac PROPERTIES INSTALL_RPATH "$ORIGIN/${invjac_module_to_lib}")
endif()
install(TARGETS _invjac LIBRARY DESTINATION ${INVJAC_PYTHON_INSTALL_DIR}/invjac)
install(FILES ${INVJAC_PYTHON_FILES} DESTINATION ${INVJAC_PYTHON_INSTALL_DIR}/invjac)

# tests/python: one ctest entry per pytest file (they run in parallel with the
# C++ suites), against the package in the build tree.
if(INVJAC_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE invjac_no_pytest
                  OUTPUT_QUIET ERROR_QUIET)
  if(invjac_no_pytest EQUAL 0)
    file(GLOB INVJAC_PYTESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/python/test_*.py)
    foreach(file ${INVJAC_PYTESTS})
      get_filename_component(name ${file} NAME_WE)
      add_test(NAME python.${name}
               COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${file}
               WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
      # A file whose every test skipped (a missing Debian package) is
      # reported skipped, with pytest's reasons (-rs) in the output.
      set_tests_properties(python.${name} PROPERTIES SKIP_REGULAR_EXPRESSION "(^|\n)[0-9]+ skipped in ")
      # pip builds in BUILD/setuptools: one at a time (docs.check runs the README's pip install too).
      if(name STREQUAL "test_pip")
        set_tests_properties(python.${name} PROPERTIES RESOURCE_LOCK invjac_pip_build)
      endif()
      set_tests_properties(python.${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
        "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;INVJAC_SOURCE_DIR=${PROJECT_SOURCE_DIR};INVJAC_BINARY_DIR=${PROJECT_BINARY_DIR}")
    endforeach()
  else()
    message(STATUS "invjac: pytest not found for ${Python3_EXECUTABLE}: the Python tests are not registered")
  endif()
  # docs.check: the shell and Python blocks of README.md and docs/*.md run
  # as a reader would (scripts/check-docs.py; blocks marked 'not run' are not).
  if(INVJAC_BUILD_APPS)
    add_test(NAME docs.check
             COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check-docs.py --build ${PROJECT_BINARY_DIR})
    set_tests_properties(docs.check PROPERTIES TIMEOUT 600 RESOURCE_LOCK invjac_pip_build)
  endif()
endif()
