# The Python module `xgrasp` (pybind11 over the C++ API), for Debian's python3 and its NumPy.
set(XGRASP_PYTHON /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${XGRASP_PYTHON})
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(xg_python xgrasp_module.cpp soak_module.cpp)
set_target_properties(xg_python PROPERTIES OUTPUT_NAME xgrasp
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python INSTALL_RPATH "$ORIGIN/../..")
target_link_libraries(xg_python PRIVATE xg_api)
# An extension module leaves the Python symbols to the interpreter.
target_link_options(xg_python PRIVATE LINKER:-z,undefs)
# Debian's layout: <prefix>/lib/python3/dist-packages (on sys.path for /usr).
set(XGRASP_PYTHON_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
  "Where the Python module is installed, relative to the prefix")
install(TARGETS xg_python LIBRARY DESTINATION ${XGRASP_PYTHON_DIR} COMPONENT runtime)
