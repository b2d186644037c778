cmake_minimum_required(VERSION 3.18...3.31)
project(voxsim LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)

# nanobind and Eigen both come from Python wheels (build requirements), so nothing is needed from apt.
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
execute_process(COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE CMEEL_PREFIX ERROR_QUIET)
list(APPEND CMAKE_PREFIX_PATH "${CMEEL_PREFIX}")
find_package(nanobind CONFIG REQUIRED)
find_package(Eigen3 3.4 CONFIG REQUIRED)

add_subdirectory(src/voxsim)
add_subdirectory(src/cppn)
