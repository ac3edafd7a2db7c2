# The clients against a real gyrocompd (in-process or a real process on loopback).
add_subdirectory(cli)
add_subdirectory(python)
