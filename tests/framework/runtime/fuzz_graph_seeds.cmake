# Fixture of runtime_fuzz_graph_loader: an empty output corpus for this run, and every YAML file
# under configs/ copied flat into the seed folder (configs/a/b.yaml -> a_b.yaml).
#   cmake -DSOURCE_DIR=<repo> -DOUT=<folder> -P fuzz_graph_seeds.cmake
file(REMOVE_RECURSE ${OUT}/corpus ${OUT}/seeds)
file(MAKE_DIRECTORY ${OUT}/corpus ${OUT}/seeds)
file(GLOB_RECURSE configs RELATIVE ${SOURCE_DIR}/configs ${SOURCE_DIR}/configs/*.yaml)
if(NOT configs)
  message(FATAL_ERROR "no YAML file under ${SOURCE_DIR}/configs")
endif()
foreach(c ${configs})
  string(REPLACE "/" "_" flat ${c})
  configure_file(${SOURCE_DIR}/configs/${c} ${OUT}/seeds/${flat} COPYONLY)
endforeach()
list(LENGTH configs n)
message(STATUS "${n} seed graphs from configs/")
