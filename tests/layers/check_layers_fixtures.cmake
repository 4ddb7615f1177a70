# The layer check held to its word: on a tiny tree that keeps the rule it passes, and each case
# below adds one violation to a fresh copy of that tree, which it must refuse with the finding
# the case expects. So the check on the real tree (layer_check) cannot pass by finding nothing.
#   cmake -DCHECKER=<check_layers.cmake> -DWORK_DIR=<scratch folder> -P check_layers_fixtures.cmake
cmake_minimum_required(VERSION 3.22)
if(NOT EXISTS "${CHECKER}" OR NOT WORK_DIR)
  message(FATAL_ERROR "expected -DCHECKER=<check_layers.cmake> -DWORK_DIR=<folder>")
endif()

# The good tree: two components (b with a core library and a plugin), a control law, an app and
# a framework header; each unit includes its own headers and the framework's, and names others
# only in comments.
function(write_good_tree dir)
  file(REMOVE_RECURSE "${dir}")
  file(WRITE "${dir}/framework/include/selfmotion/shared/shared.hpp" "#pragma once\nint shared();\n")
  file(WRITE "${dir}/framework/shared/shared.cpp" "#include \"selfmotion/shared/shared.hpp\"\nint shared() { return 1; }\n")
  file(WRITE "${dir}/components/a/CMakeLists.txt"
    "# Like components/b, but on its own (this comment names b and does not count).\n"
    "add_library(a_core STATIC a.cpp)\n"
    "target_include_directories(a_core PUBLIC \${CMAKE_CURRENT_SOURCE_DIR})\n"
    "selfmotion_add_plugin(a SOURCES plugin.cpp LIBRARIES a_core selfmotion::shared)\n")
  file(WRITE "${dir}/components/a/a.hpp" "#pragma once\n#include \"selfmotion/shared/shared.hpp\"\n")
  file(WRITE "${dir}/components/a/a.cpp" "#include \"a.hpp\"\n#include <vector>\n#include \"detail/a_detail.hpp\"\n")
  file(WRITE "${dir}/components/a/detail/a_detail.hpp" "#pragma once\n#include \"../a.hpp\"\n")
  file(WRITE "${dir}/components/a/plugin.cpp" "#include \"a.hpp\"\n")
  file(WRITE "${dir}/components/b/CMakeLists.txt"
    "add_library(b_core STATIC b.cpp)\n"
    "selfmotion_add_plugin(b SOURCES plugin.cpp LIBRARIES b_core)\n")
  file(WRITE "${dir}/components/b/b.hpp" "#pragma once\n")
  file(WRITE "${dir}/components/b/b.cpp" "#include \"b.hpp\"\n")
  file(WRITE "${dir}/components/b/plugin.cpp" "#include \"b.hpp\"\n")
  file(WRITE "${dir}/plugins/law/CMakeLists.txt" "selfmotion_add_plugin(law SOURCES law.cpp LIBRARIES selfmotion::control)\n")
  file(WRITE "${dir}/plugins/law/law.cpp" "#include \"selfmotion/shared/shared.hpp\"\n")
  file(WRITE "${dir}/apps/cli/CMakeLists.txt" "add_executable(cli main.cpp)\nadd_dependencies(cli selfmotion_plugins)\n")
  file(WRITE "${dir}/apps/cli/main.cpp" "#include \"selfmotion/shared/shared.hpp\"\nint main() {}\n")
endfunction()

set(_failures 0)
# run_case(NAME EXPECT_PASS|EXPECT_FAIL REGEX [FILE CONTENT]...): the good tree plus each FILE
# appended CONTENT, checked; a failing case must print a finding matching REGEX.
function(run_case name expect regex)
  set(dir "${WORK_DIR}/${name}")
  write_good_tree("${dir}")
  set(_args ${ARGN})
  while(_args)
    list(POP_FRONT _args file content)
    file(APPEND "${dir}/${file}" "${content}\n")
  endwhile()
  execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${dir} -P ${CHECKER}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(text "${out}${err}")
  set(ok TRUE)
  if(expect STREQUAL "EXPECT_PASS")
    if(NOT rc EQUAL 0)
      set(ok FALSE)
    endif()
  elseif(rc EQUAL 0 OR NOT text MATCHES "${regex}")
    set(ok FALSE)
  endif()
  if(ok)
    message(STATUS "ok   ${name} (${expect}, exit ${rc})")
  else()
    message("FAIL ${name}: expected ${expect} matching '${regex}', got exit ${rc}:\n${text}")
    math(EXPR f "${_failures} + 1")
    set(_failures ${f} PARENT_SCOPE)
  endif()
endfunction()

run_case(good EXPECT_PASS "")
run_case(relative_include EXPECT_FAIL
  "components/a/a.cpp: #include \"\\.\\./b/b.hpp\" is a header of components/b"
  components/a/a.cpp "#include \"../b/b.hpp\"")
run_case(rooted_include EXPECT_FAIL
  "components/a/a.hpp: #include <components/b/b.hpp> is a header of components/b"
  components/a/a.hpp "#include <components/b/b.hpp>")
run_case(include_folder EXPECT_FAIL
  "components/a/CMakeLists.txt: names components/b.*components/a/a.cpp: #include \"b.hpp\" is a header of components/b|components/a/a.cpp: #include \"b.hpp\" is a header of components/b.*components/a/CMakeLists.txt: names components/b"
  components/a/CMakeLists.txt "target_include_directories(a_core PRIVATE \${PROJECT_SOURCE_DIR}/components/b)"
  components/a/a.cpp "#include \"b.hpp\"")
run_case(sibling_folder EXPECT_FAIL
  "components/a/CMakeLists.txt: names components/b"
  components/a/CMakeLists.txt "target_sources(a_core PRIVATE ../b/b.cpp)")
run_case(links_core EXPECT_FAIL
  "components/a/CMakeLists.txt: uses target b_core of components/b"
  components/a/CMakeLists.txt "target_link_libraries(a_core PUBLIC b_core)")
run_case(links_plugin EXPECT_FAIL
  "components/a/CMakeLists.txt: uses target selfmotion_b of components/b"
  components/a/CMakeLists.txt "add_dependencies(a_core selfmotion_b)")
run_case(law_includes_component EXPECT_FAIL
  "plugins/law/law.cpp: #include \"\\.\\./\\.\\./components/a/a.hpp\" is a header of components/a"
  plugins/law/law.cpp "#include \"../../components/a/a.hpp\"")
run_case(app_includes_component EXPECT_FAIL
  "apps/cli/main.cpp: #include \"\\.\\./\\.\\./components/b/b.hpp\" is a header of components/b"
  apps/cli/main.cpp "#include \"../../components/b/b.hpp\"")
run_case(framework_includes_component EXPECT_FAIL
  "framework/shared/shared.cpp: #include \"\\.\\./\\.\\./components/a/a.hpp\" is a header of components/a"
  framework/shared/shared.cpp "#include \"../../components/a/a.hpp\"")

if(_failures GREATER 0)
  message(FATAL_ERROR "check_layers fixtures: ${_failures} case(s) went the wrong way")
endif()
message(STATUS "check_layers fixtures: every case as expected")
