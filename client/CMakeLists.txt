# The clients: they depend on the API (proto/) only, never on core or server.
add_subdirectory(cli)
add_subdirectory(python)
