cmake_minimum_required(VERSION 3.18...3.31)
project(voxsim LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)

# nanobind comes from its Python wheel (a build requirement), so nothing is needed from apt. The engine
# uses no linear-algebra library: its small vector and quaternion types keep the model's exact
# evaluation order, which the reference traces require bit for bit (docs/deviations.md, P4b).
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

add_subdirectory(src/voxsim)
add_subdirectory(src/cppn)
