# eulerlab template (C++): builds build/eulerlab-adapter, a program for `eulerlab check exec:...`.
#   cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build
cmake_minimum_required(VERSION 3.16)
project(eulerlab_adapter LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_executable(eulerlab-adapter main.cpp)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  # No -ffast-math: it breaks NaN handling and the last bits that eulerlab's precision check measures.
  target_compile_options(eulerlab-adapter PRIVATE -Wall -Wextra)
endif()
