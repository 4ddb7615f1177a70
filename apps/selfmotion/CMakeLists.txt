add_executable(selfmotion_cli
  main.cpp
  graph_commands.cpp
  plugin_markdown.cpp
  outcome.cpp
  echo_command.cpp
  request_command.cpp
  experiment_command.cpp
  experiment_spec.cpp
  scene_study.cpp
  study_command.cpp
  robot_command.cpp
  view_commands.cpp)
set_target_properties(selfmotion_cli PROPERTIES OUTPUT_NAME selfmotion)
# urdfdom's console_bridge: `robot` folds its parse errors into its own message.
target_link_libraries(selfmotion_cli PRIVATE selfmotion::runtime selfmotion::arm selfmotion::geometry selfmotion::scene
                                             selfmotion::recording PkgConfig::URDFDOM)
target_compile_options(selfmotion_cli PRIVATE ${SELFMOTION_WARNINGS})
# The CLI is the one binary users start: building it builds the plugins it loads.
add_dependencies(selfmotion_cli selfmotion_plugins)

# `cmake --build build --target docs_tables`: the pages' parameter tables, regenerated from the
# manifests (docs/components/update_tables.sh; the docs_tables_test checks them).
add_custom_target(docs_tables
  COMMAND bash ${PROJECT_SOURCE_DIR}/docs/components/update_tables.sh ${PROJECT_BINARY_DIR}
  DEPENDS selfmotion_cli
  COMMENT "Regenerating the generated tables of docs/components/*.md and docs/CONTROL_LAWS.md")
