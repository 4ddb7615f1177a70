# install_example_test (cmake -P): what docs/PLUGINS.md tells an out-of-tree author to do, run
# end to end. Installs the build into a fresh temporary prefix, configures and builds
# docs/examples/out_of_tree_law against it with find_package(selfmotion) alone, and runs the
# example's own tests (the conformance suite on its law, the TestContext on its component).
#   -DBUILD_DIR=<selfmotion build> -DEXAMPLE_DIR=<example source> -DGENERATOR=<generator>
foreach(v BUILD_DIR EXAMPLE_DIR GENERATOR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "install_example.cmake: -D${v}=... expected")
  endif()
endforeach()

string(RANDOM LENGTH 8 ALPHABET abcdefghijklmnopqrstuvwxyz0123456789 _suffix)
set(root /tmp/selfmotion_install_example_${_suffix})
file(REMOVE_RECURSE ${root})
file(MAKE_DIRECTORY ${root})

function(step what)
  string(TIMESTAMP t0 "%s")
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  string(TIMESTAMP t1 "%s")
  math(EXPR dt "${t1} - ${t0}")
  message(STATUS "${what}: ${dt} s")
  if(NOT rc EQUAL 0)
    message("${out}")
    message(FATAL_ERROR "${what} failed (${rc}); left for inspection: ${root}")
  endif()
  set(step_output "${out}" PARENT_SCOPE)
endfunction()

step("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${root}/staged)
# Moved once installed: the package, and the defaults of the conformance suite, must find the
# prefix from where it is, not from where it was installed.
file(RENAME ${root}/staged ${root}/prefix)
step("configure the example" ${CMAKE_COMMAND} -S ${EXAMPLE_DIR} -B ${root}/build -G ${GENERATOR}
     -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${root}/prefix)
step("build the example" ${CMAKE_COMMAND} --build ${root}/build -j2)
step("run the example's tests" ${CMAKE_CTEST_COMMAND} --test-dir ${root}/build -V)
message("${step_output}")
# Every case ran: 5 conformance cases and the counters' self-check, 3 of the component.
foreach(expected "100% tests passed, 0 tests failed out of 2" "[  PASSED  ] 6 tests" "[  PASSED  ] 3 tests"
                 "ControlLawConformance/posture_hold.UpdateAllocatesNothingAndLocksNothing")
  string(FIND "${step_output}" "${expected}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "expected '${expected}' in the example's ctest output; left in ${root}")
  endif()
endforeach()
file(REMOVE_RECURSE ${root})
