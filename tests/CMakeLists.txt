# Tests mirror the source tree: tests/framework/runtime tests framework/runtime, and so on.
# Every DDS participant a test starts uses the loopback-only configuration (see
# framework/runtime/dds_config.cpp); each test picks its own domain id so that tests running
# side by side never see each other's topics.
selfmotion_add_subdirectories()

# A sanitized build (SELFMOTION_SANITIZE, top-level CMakeLists.txt): every test, and every CLI
# process a test starts (they inherit the environment), gets the runtime options; a finding
# fails the test. TSan reads the suppressions for the uninstrumented system libraries only
# (tests/sanitizers/tsan.supp, docs/SANITIZERS.md): never for our code. CMake 3.25 sets test
# properties in the test's own folder only, and a folder's CTestTestfile includes its
# TEST_INCLUDE_FILES before its tests: the included file wraps add_test, so each test gets the
# options as it is added (ENVIRONMENT_MODIFICATION: a test's own ENVIRONMENT stays as it is).
if(SELFMOTION_SANITIZE)
  set(_supp ${CMAKE_CURRENT_SOURCE_DIR}/sanitizers)
  set(_sanitizer_env
    "ASAN_OPTIONS=set:detect_leaks=1:halt_on_error=1:detect_stack_use_after_return=1:strict_init_order=1"
    "UBSAN_OPTIONS=set:print_stacktrace=1:halt_on_error=1"
    "LSAN_OPTIONS=set:suppressions=${_supp}/lsan.supp:print_suppressions=0"
    "TSAN_OPTIONS=set:suppressions=${_supp}/tsan.supp:halt_on_error=1:second_deadlock_stack=1:print_suppressions=0")
  function(_selfmotion_sanitizer_env dir)
    get_property(_tests DIRECTORY ${dir} PROPERTY TESTS)
    get_property(_bin DIRECTORY ${dir} PROPERTY BINARY_DIR)
    if(_tests)
      set(_file ${_bin}/sanitizer_env.cmake)
      # Once per ctest run (commands are global to it; a second wrap would call itself).
      file(WRITE ${_file} "if(NOT COMMAND _selfmotion_sanitizer_wrapped)\n"
                          "  function(_selfmotion_sanitizer_wrapped)\n  endfunction()\n"
                          "  macro(add_test name)\n    _add_test(\${name} \${ARGN})\n"
                          "    set_tests_properties(\${name} PROPERTIES ENVIRONMENT_MODIFICATION \"${_sanitizer_env}\")\n"
                          "  endmacro()\nendif()\n")
      set_property(DIRECTORY ${dir} APPEND PROPERTY TEST_INCLUDE_FILES ${_file})
    endif()
    get_property(_subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
    foreach(d ${_subdirs})
      _selfmotion_sanitizer_env(${d})
    endforeach()
  endfunction()
  _selfmotion_sanitizer_env(${CMAKE_CURRENT_SOURCE_DIR})
endif()
