cmake_minimum_required(VERSION 3.24)
project(touchaffect VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(TOUCHAFFECT_SANITIZE "" CACHE STRING "Sanitizers: empty, address (ASan+UBSan) or thread (TSan)")
option(TOUCHAFFECT_BUILD_APP "Build the GUI/headless app and views (needs GL, ImGui)" ON)
option(TOUCHAFFECT_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TOUCHAFFECT_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(TOUCHAFFECT_BUILD_FUZZ "Build the libFuzzer targets (needs clang)" OFF)

set(TOUCHAFFECT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # Eigen's own headers trigger these with GCC 12.
  list(APPEND TOUCHAFFECT_WARNINGS -Wno-maybe-uninitialized -Wno-array-bounds -Wno-stringop-overflow)
endif()

if(CMAKE_BUILD_TYPE STREQUAL "Release")
  # ASan's instrumented code (the ASan job's and the fuzzers') compiles a third faster at -O1, its
  # documented level: compiling is most of those jobs' time in CI. The other builds are the
  # product's -O2.
  if(TOUCHAFFECT_SANITIZE STREQUAL "address" OR TOUCHAFFECT_BUILD_FUZZ)
    add_compile_options(-O1)
  else()
    add_compile_options(-O2)
  endif()
endif()
if(TOUCHAFFECT_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(TOUCHAFFECT_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PNG REQUIRED)
find_package(GIF 5 REQUIRED)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
pkg_check_modules(SERIAL REQUIRED IMPORTED_TARGET libserialport)  # serial:// inputs
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)           # osc.udp:// inputs
# The learners beside the forest (core/learners/): XGBoost's C API and libsvm, in memory only.
find_path(XGBOOST_INCLUDE_DIR xgboost/c_api.h REQUIRED)
find_library(XGBOOST_LIBRARY xgboost REQUIRED)
find_path(LIBSVM_INCLUDE_DIR libsvm/svm.h REQUIRED)
find_library(LIBSVM_LIBRARY svm REQUIRED)

# core: the engine. Plain C++ and Eigen; no GL, no ImGui, no file formats beyond its own.
file(GLOB_RECURSE CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
add_library(core STATIC ${CORE_SOURCES})
target_include_directories(core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(core PUBLIC Eigen3::Eigen Threads::Threads)
target_include_directories(core SYSTEM PRIVATE ${XGBOOST_INCLUDE_DIR} ${LIBSVM_INCLUDE_DIR})
target_link_libraries(core PRIVATE ${XGBOOST_LIBRARY} ${LIBSVM_LIBRARY})
target_compile_options(core PRIVATE ${TOUCHAFFECT_WARNINGS})
target_compile_definitions(core PUBLIC TOUCHAFFECT_VERSION="${PROJECT_VERSION}")
# The forest's split kernels: one file per instruction set, each built with its own flags and
# exporting only its kernel table (core/forest/kernels/table.hpp). None fuses a multiply and an add
# (-ffp-contract=off), so every level rounds each score as the portable one does.
set(TA_KERNELS ${CMAKE_CURRENT_SOURCE_DIR}/core/forest/kernels)
set(TA_AVX512_FLAGS -mavx512f -mavx512cd -mavx512bw -mavx512dq -mavx512vl -mavx512vpopcntdq)
set_source_files_properties(${TA_KERNELS}/portable.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  set_source_files_properties(${TA_KERNELS}/avx2.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
  set_source_files_properties(${TA_KERNELS}/avx512.cpp PROPERTIES
    COMPILE_OPTIONS "${TA_AVX512_FLAGS};-ffp-contract=off")
  set_source_files_properties(${TA_KERNELS}/avx512vbmi2.cpp PROPERTIES
    COMPILE_OPTIONS "${TA_AVX512_FLAGS};-mavx512vbmi;-mavx512vbmi2;-mavx512bitalg;-ffp-contract=off")
endif()

# io: study files (CSV, HDF5, HAART), exports, PNG.
file(GLOB IO_SOURCES CONFIGURE_DEPENDS io/*.cpp)
add_library(io STATIC ${IO_SOURCES})
target_link_libraries(io PUBLIC core PkgConfig::HDF5 ZLIB::ZLIB PNG::PNG GIF::GIF
                      nlohmann_json::nlohmann_json PkgConfig::SERIAL PkgConfig::LIBLO util)
target_compile_options(io PRIVATE ${TOUCHAFFECT_WARNINGS})

if(TOUCHAFFECT_BUILD_APP)
  pkg_check_modules(GUI REQUIRED IMPORTED_TARGET imgui glfw3 egl libpng)
  find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

  # Shaders are embedded in the binary so the app runs from anywhere.
  file(GLOB SHADER_FILES CONFIGURE_DEPENDS shaders/*.glsl)
  set(SHADER_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_shaders.hpp)
  add_custom_command(
    OUTPUT ${SHADER_HEADER}
    COMMAND ${CMAKE_COMMAND} -DOUT=${SHADER_HEADER} -DSHADERS="${SHADER_FILES}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
    DEPENDS ${SHADER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake)

  file(GLOB VIEWS_SOURCES CONFIGURE_DEPENDS views/*.cpp)
  add_library(views STATIC ${VIEWS_SOURCES} ${SHADER_HEADER})
  target_include_directories(views PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_link_libraries(views PUBLIC io PkgConfig::GUI OpenGL::OpenGL)
  target_compile_options(views PRIVATE ${TOUCHAFFECT_WARNINGS})

  # app_lib: everything of the app but main(), so the tests can drive it.
  file(GLOB_RECURSE APP_SOURCES CONFIGURE_DEPENDS app/*.cpp)
  list(REMOVE_ITEM APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/app/main.cpp)
  add_library(app_lib STATIC ${APP_SOURCES})
  target_link_libraries(app_lib PUBLIC views CLI11::CLI11 OpenGL::EGL)
  target_compile_options(app_lib PRIVATE ${TOUCHAFFECT_WARNINGS})

  add_executable(touchaffect app/main.cpp)
  # Commands register themselves from static objects: keep every object of app_lib.
  target_link_libraries(touchaffect PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,app_lib>")
  target_compile_options(touchaffect PRIVATE ${TOUCHAFFECT_WARNINGS})
endif()


# What a test or benchmark program links: the whole app when its name matches `app_pattern`
# (empty when the app is not built: skip the program), else io (and core).
function(touchaffect_program_deps out name app_pattern)
  if(name MATCHES "${app_pattern}")
    if(TOUCHAFFECT_BUILD_APP)
      set(${out} "$<LINK_LIBRARY:WHOLE_ARCHIVE,app_lib>" PARENT_SCOPE)
    else()
      set(${out} "" PARENT_SCOPE)
    endif()
  else()
    set(${out} io PARENT_SCOPE)
  endif()
endfunction()

if(TOUCHAFFECT_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB TEST_SOURCES CONFIGURE_DEPENDS tests/test_*.cpp)
  # Tests that run the real binary skip themselves when it is not built (empty path).
  set(TOUCHAFFECT_BINARY_PATH "")
  if(TARGET touchaffect)
    set(TOUCHAFFECT_BINARY_PATH "$<TARGET_FILE:touchaffect>")
  endif()
  foreach(src ${TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    # tests/test_gui_*.cpp and tests/test_app_*.cpp need the app; the rest only core and io.
    touchaffect_program_deps(deps ${name} "^test_(gui|app)_")
    if(NOT deps)
      continue()
    endif()
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${deps} GTest::gtest GTest::gtest_main)
    target_compile_options(${name} PRIVATE ${TOUCHAFFECT_WARNINGS})
    target_compile_definitions(${name} PRIVATE
      TOUCHAFFECT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      TOUCHAFFECT_BINARY="${TOUCHAFFECT_BINARY_PATH}")
    gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
  endforeach()

  # tests/system/: the built binary run as a user would, on broken inputs and faults. Only
  # the binary and the harness: no library of ours is linked.
  file(GLOB SYSTEM_TEST_SOURCES CONFIGURE_DEPENDS tests/system/test_*.cpp)
  foreach(src ${SYSTEM_TEST_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main Threads::Threads)
    target_compile_options(${name} PRIVATE ${TOUCHAFFECT_WARNINGS})
    target_compile_definitions(${name} PRIVATE
      TOUCHAFFECT_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
      TOUCHAFFECT_BINARY="${TOUCHAFFECT_BINARY_PATH}")
    if(TOUCHAFFECT_SANITIZE)
      target_compile_definitions(${name} PRIVATE TOUCHAFFECT_SANITIZED)
    endif()
    if(TARGET touchaffect)
      add_dependencies(${name} touchaffect)
    endif()
    gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60
                         PROPERTIES LABELS system)
  endforeach()
endif()

if(TOUCHAFFECT_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS bench/bench_*.cpp)
  foreach(src ${BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    # bench/bench_frame*.cpp render the app (headless EGL) and need app_lib; the rest io+core.
    touchaffect_program_deps(deps ${name} "^bench_frame")
    if(NOT deps)
      continue()
    endif()
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ${deps} benchmark::benchmark)
    target_compile_options(${name} PRIVATE ${TOUCHAFFECT_WARNINGS})
  endforeach()
endif()

if(TOUCHAFFECT_BUILD_FUZZ)
  file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS tests/fuzz/fuzz_*.cpp)
  foreach(src ${FUZZ_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_libraries(${name} PRIVATE io)
  endforeach()
endif()
