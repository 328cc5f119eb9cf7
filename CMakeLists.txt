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
option(SPHEAR_TSAN "Build with ThreadSanitizer (tools/test.sh: build-tsan, tests/tsan.supp)" OFF)
option(SPHEAR_FUZZ "Build libFuzzer targets (needs clang)" OFF)
if(SPHEAR_SANITIZE AND SPHEAR_TSAN)
  message(FATAL_ERROR "SPHEAR_SANITIZE and SPHEAR_TSAN exclude each other (ASan and TSan cannot share a process): use two build folders")
endif()

add_compile_definitions(_POSIX_C_SOURCE=200809L SPHEAR_VERSION="${PROJECT_VERSION}")
add_compile_options(-Wall -Wextra -pedantic -Wshadow -Wconversion -Werror
  $<$<COMPILE_LANGUAGE:C>:-Wmissing-prototypes>)
if(SPHEAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SPHEAR_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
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

# cmake --install BUILD --prefix P: P/bin/sphear-gen and its data root P/share/sphear-gen, laid
# out like a checkout (base/sp_paths.h finds it from the executable's location): recipes/, docs/,
# LICENSE, NOTICE (the ICT-FaceKit and FaceMesh notices), model/head/ict-facekit.sha256 and
# tools/fetch-ict.sh (to download the ICT-FaceKit sources), the FaceMesh file `model build` reads
# (node_modules/@mediapipe/face_mesh, when npm ci has installed it) and the Python reader
# (python/: pip install P/share/sphear-gen/python). The head model is not installed: build it
# with `sphear-gen model build -o FILE` and pass --model FILE or $SPHEAR_MODEL.
include(GNUInstallDirs)
set(SPHEAR_SHARE ${CMAKE_INSTALL_DATADIR}/sphear-gen)
install(TARGETS sphear-gen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY recipes docs DESTINATION ${SPHEAR_SHARE})
install(FILES LICENSE NOTICE README.md DESTINATION ${SPHEAR_SHARE})
install(FILES model/head/ict-facekit.sha256 DESTINATION ${SPHEAR_SHARE}/model/head)
install(FILES model/head/landmarks_triangulated.json DESTINATION ${SPHEAR_SHARE}/model/head)
install(PROGRAMS tools/fetch-ict.sh DESTINATION ${SPHEAR_SHARE}/tools)
set(SPHEAR_FACEMESH_DIR ${CMAKE_SOURCE_DIR}/node_modules/@mediapipe/face_mesh)
install(FILES ${SPHEAR_FACEMESH_DIR}/face_mesh_solution_packed_assets.data ${SPHEAR_FACEMESH_DIR}/package.json
  ${SPHEAR_FACEMESH_DIR}/README.md DESTINATION ${SPHEAR_SHARE}/node_modules/@mediapipe/face_mesh OPTIONAL)
install(DIRECTORY python/ DESTINATION ${SPHEAR_SHARE}/python
  PATTERN "__pycache__" EXCLUDE PATTERN "*.egg-info" EXCLUDE PATTERN "build" EXCLUDE)
