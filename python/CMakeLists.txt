# The `shapesac` Python module (pybind11, NumPy): Debian pybind11-dev,
# python3-dev, python3-numpy; its tests need python3-pytest. Without them the
# module is skipped with a message and the rest of the build is unchanged.
# docs/python.md says how to use it.

# Debian's own interpreter, where python3-numpy and python3-pytest live, unless
# the caller names one (-DPython3_EXECUTABLE=...): a python3 earlier on PATH
# (pyenv, a virtualenv) usually lacks the Debian packages.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.7 QUIET COMPONENTS Interpreter Development.Module NumPy)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND)
  message(STATUS "shapesac Python module skipped: needs python3-dev and python3-numpy (Debian)")
  return()
endif()
find_package(pybind11 2.6 CONFIG QUIET)
find_package(nlohmann_json 3 CONFIG QUIET)
if(NOT pybind11_FOUND OR NOT TARGET nlohmann_json::nlohmann_json)
  message(STATUS "shapesac Python module skipped: needs pybind11-dev and nlohmann-json3-dev (Debian)")
  return()
endif()

# One translation unit, no link-time optimisation (NO_EXTRAS: it would compile
# the module twice); -O3 whatever the build type, as the library's Release
# builds: the engine is the hot part and is inlined from the headers, and g++'s
# -O2 leaves the refit's lane loops scalar. No -march=native: the module must
# run on the machine that imports it (the kernels choose AVX2/AVX-512 at run time).
pybind11_add_module(shapesac_python MODULE NO_EXTRAS shapesac_module.cpp)
target_link_libraries(shapesac_python PRIVATE shapesac::shapesac shapesac::io nlohmann_json::nlohmann_json)
target_compile_options(shapesac_python PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${SHAPESAC_WARNINGS_AS_ERRORS}>:-Werror> -O3)
target_compile_definitions(shapesac_python PRIVATE SHAPESAC_VERSION="${PROJECT_VERSION}")
set(SHAPESAC_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "Where the built module and its stubs are (PYTHONPATH)")
set_target_properties(shapesac_python PROPERTIES OUTPUT_NAME shapesac LIBRARY_OUTPUT_DIRECTORY ${SHAPESAC_PYTHON_DIR})
# The type stubs beside the module, so IDEs and mypy complete it from the build folder too.
add_custom_command(TARGET shapesac_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/shapesac.pyi ${SHAPESAC_PYTHON_DIR}/shapesac.pyi)
message(STATUS "shapesac Python module: ${SHAPESAC_PYTHON_DIR} (Python ${Python3_VERSION}, ${Python3_EXECUTABLE})")

# Install where Debian's python3 looks for a prefix's modules:
# <prefix>/lib/python3.X/dist-packages (/usr/local/lib/python3.11/dist-packages
# for the default prefix). Override with -DSHAPESAC_PYTHON_INSTALL_DIR=...
set(SHAPESAC_PYTHON_INSTALL_DIR "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages" CACHE STRING
    "Install folder of the Python module, relative to CMAKE_INSTALL_PREFIX")
install(TARGETS shapesac_python LIBRARY DESTINATION ${SHAPESAC_PYTHON_INSTALL_DIR})
install(FILES shapesac.pyi DESTINATION ${SHAPESAC_PYTHON_INSTALL_DIR})
install(CODE "
  set(_dir \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${SHAPESAC_PYTHON_INSTALL_DIR}\")
  execute_process(COMMAND \"${Python3_EXECUTABLE}\" -c \"import sys; print('\${_dir}' in sys.path)\"
                  OUTPUT_VARIABLE _on_path OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(_on_path STREQUAL \"True\")
    message(STATUS \"shapesac Python module: \${_dir} (on ${Python3_EXECUTABLE}'s sys.path)\")
  else()
    message(STATUS \"shapesac Python module: \${_dir}; ${Python3_EXECUTABLE} does not look there: export PYTHONPATH=\${_dir}\")
  endif()")

# The pytest suite (tests/python/) as one CTest test, on the built module.
# Real frames come from SHAPESAC_DATA_DIR; tests that need them skip without.
if(SHAPESAC_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest" RESULT_VARIABLE _no_pytest OUTPUT_QUIET ERROR_QUIET)
  if(_no_pytest)
    message(STATUS "shapesac Python tests skipped: needs python3-pytest (Debian)")
  else()
    set(_env "PYTHONPATH=${SHAPESAC_PYTHON_DIR}" "SHAPESAC_DATA=${SHAPESAC_DATA_DIR}" "PYTHONDONTWRITEBYTECODE=1")
    if(TARGET shapesac_cli)  # the equality tests compare with the tool's JSON
      list(APPEND _env "SHAPESAC_CLI=$<TARGET_FILE:shapesac_cli>")
    endif()
    add_test(NAME python/pytest
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
    set_tests_properties(python/pytest PROPERTIES
      ENVIRONMENT "${_env}"
      LABELS python TIMEOUT 300)
  endif()
endif()
