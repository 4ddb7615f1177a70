# The pages' generated tables (docs/components/*.md, docs/CONTROL_LAWS.md) must be what the
# plugins' manifests print now: a manifest changed without rerunning the script fails here,
# with the diff and the command that regenerates them.
# A plugin this build leaves out (the viewer needs civetweb and npm) keeps its page's table.
set(_skip)
if(NOT TARGET selfmotion_viewer)
  list(APPEND _skip --skip viewer)
endif()
add_test(NAME docs_tables_test
         COMMAND bash ${PROJECT_SOURCE_DIR}/docs/components/update_tables.sh --check ${_skip} ${PROJECT_BINARY_DIR})
