# viewer: the browser view of a running graph or a recording. C++ side on civetweb (Debian's
# libcivetweb-dev: HTTP and WebSocket in one C library); the page is three.js, locked in
# web/package-lock.json, installed with `npm ci` and bundled with esbuild at build time into
# viewer_web/ beside the plugin (where the plugin looks for it).
# Not find_package(civetweb): Debian's package config also wants the civetweb server binary.
find_path(CIVETWEB_INCLUDE_DIR civetweb.h)
find_library(CIVETWEB_LIBRARY civetweb)
find_program(SELFMOTION_NPM npm)
if(NOT CIVETWEB_INCLUDE_DIR OR NOT CIVETWEB_LIBRARY OR NOT SELFMOTION_NPM)
  message(WARNING "viewer: not built (needs libcivetweb-dev and npm: bash .ci/setup)")
  return()
endif()
if(NOT TARGET civetweb::civetweb)
  add_library(civetweb::civetweb UNKNOWN IMPORTED GLOBAL)
  set_target_properties(civetweb::civetweb PROPERTIES IMPORTED_LOCATION ${CIVETWEB_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${CIVETWEB_INCLUDE_DIR})
endif()

# The page, built in the build tree: the sources are copied there so that node_modules never
# lands in the source folder.
set(_web_src ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(_web_build ${CMAKE_CURRENT_BINARY_DIR}/web)
set(VIEWER_WEB_DIR ${SELFMOTION_PLUGIN_BUILD_DIR}/viewer_web CACHE INTERNAL "the viewer's built page")
set(VIEWER_NODE_MODULES ${_web_build}/node_modules CACHE INTERNAL "the viewer's npm packages (three, esbuild, playwright-core)")
file(GLOB _web_sources CONFIGURE_DEPENDS ${_web_src}/src/*.js)
file(MAKE_DIRECTORY ${_web_build})
add_custom_command(
  OUTPUT ${_web_build}/node_modules/.package-lock.json
  COMMAND ${CMAKE_COMMAND} -E copy ${_web_src}/package.json ${_web_src}/package-lock.json ${_web_build}/
  COMMAND ${SELFMOTION_NPM} ci --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY ${_web_build}
  DEPENDS ${_web_src}/package.json ${_web_src}/package-lock.json
  COMMENT "viewer: npm ci (three.js, esbuild, playwright-core)")
add_custom_command(
  OUTPUT ${VIEWER_WEB_DIR}/viewer.js ${VIEWER_WEB_DIR}/index.html
  COMMAND ${CMAKE_COMMAND} -E make_directory ${VIEWER_WEB_DIR}
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${_web_src}/src ${_web_build}/src
  COMMAND ${_web_build}/node_modules/.bin/esbuild ${_web_build}/src/main.js --bundle --minify --format=esm
          --target=es2020 --log-level=warning --outfile=${VIEWER_WEB_DIR}/viewer.js
  COMMAND ${CMAKE_COMMAND} -E copy ${_web_src}/index.html ${VIEWER_WEB_DIR}/index.html
  WORKING_DIRECTORY ${_web_build}
  DEPENDS ${_web_build}/node_modules/.package-lock.json ${_web_sources} ${_web_src}/index.html
  COMMENT "viewer: bundling the page with esbuild")
add_custom_target(selfmotion_viewer_web DEPENDS ${VIEWER_WEB_DIR}/viewer.js ${VIEWER_WEB_DIR}/index.html)

# Frames, recordings, voxel sets and the server: a static library for the plugin and its tests.
add_library(selfmotion_viewer_core STATIC foxglove_server.cpp frames.cpp recording.cpp recording_mcap.cpp voxel_set.cpp web_server.cpp)
target_include_directories(selfmotion_viewer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(selfmotion_viewer_core PUBLIC selfmotion::arm selfmotion::geometry selfmotion::scene
  selfmotion::runtime selfmotion::recording civetweb::civetweb)
target_compile_options(selfmotion_viewer_core PRIVATE ${SELFMOTION_WARNINGS})
set_target_properties(selfmotion_viewer_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

selfmotion_add_plugin(viewer SOURCES viewer.cpp LIBRARIES selfmotion_viewer_core)
add_dependencies(selfmotion_viewer selfmotion_viewer_web)
install(DIRECTORY ${VIEWER_WEB_DIR}/ DESTINATION lib/selfmotion/plugins/viewer_web)
