# The Python module `twinbench` (pybind11 over tools/engine; README "Python"), for Debian's
# python3 (numpy and pytest from Debian too), and its pytest suite under ctest.
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.10 CONFIG REQUIRED)
pybind11_add_module(twinbench_python MODULE twinbench_module.cpp)
set_target_properties(twinbench_python PROPERTIES OUTPUT_NAME twinbench)
target_link_libraries(twinbench_python PRIVATE twinbench_tools)
twinbench_warnings(twinbench_python)

if(TWINBENCH_BUILD_TESTS)
  # From the repository's root, as the README's example runs (its hand model in out/default/).
  add_test(NAME PythonModule
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/tests
           WORKING_DIRECTORY ${TWINBENCH_SOURCE_DIR})
  set_tests_properties(PythonModule PROPERTIES
    TIMEOUT 600
    ENVIRONMENT "PYTHONDONTWRITEBYTECODE=1;PYTHONPATH=$<TARGET_FILE_DIR:twinbench_python>;TWINBENCH_SOURCE_DIR=${TWINBENCH_SOURCE_DIR};TWINBENCH_BINARY_DIR=${CMAKE_BINARY_DIR}")
endif()
