# An xgrasp user's program, built out of tree against an install:
#   cmake -S examples/cpp -B /tmp/ex -DCMAKE_PREFIX_PATH=<prefix> && cmake --build /tmp/ex
cmake_minimum_required(VERSION 3.22)
project(xgrasp_example_cpp LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(xgrasp 0.1 REQUIRED)
add_executable(predict_grasp predict_grasp.cpp)
target_link_libraries(predict_grasp PRIVATE xgrasp::xgrasp)
