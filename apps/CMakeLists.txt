# The applications of the library: the paper reproductions and the command line.
add_subdirectory(reproduce)
add_subdirectory(cli)
