# sphear-gen: synthetic face datasets from a SPHEAR-style head model and an Embree path tracer.
# Folders are the architecture (docs/architecture.md): base/ (shared utilities), image/ (image
# files and colour), render/ (the path tracer), model/{head,hair,appearance}/ (the head model),
# gen/{toml,recipe,pipeline,dataset,cli}/ (recipes to datasets), tests/, bench/.
# One static library per folder; a folder may include only the headers of the libraries it links.
cmake_minimum_required(VERSION 3.25)
project(sphear_gen VERSION 0.1.0 LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are refused: use cmake -S . -B build")
endif()

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SPHEAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPHEAR_FUZZ "Build libFuzzer targets (needs clang)" OFF)

add_compile_definitions(_POSIX_C_SOURCE=200809L SPHEAR_VERSION="${PROJECT_VERSION}"
  SPHEAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
add_compile_options(-Wall -Wextra -pedantic -Werror)
if(SPHEAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(embree 3 REQUIRED)
# Debian's OpenImageIO/OpenEXR CMake configs reference tool binaries from other packages,
# so these come through pkg-config.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
pkg_check_modules(OCIO REQUIRED IMPORTED_TARGET OpenColorIO)
pkg_check_modules(OPENEXR REQUIRED IMPORTED_TARGET OpenEXR)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)

enable_testing()
foreach(dir base image render model gen tests bench)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
