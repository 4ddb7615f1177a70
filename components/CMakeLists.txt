# One folder per plugin; each builds a shared library into the plugin folder.
selfmotion_add_subdirectories()
