# User-facing command-line programs, one folder each.
add_subdirectory(plot)
add_subdirectory(digitus-sim)
add_subdirectory(digitus-ident)
add_subdirectory(digitus-topic)
add_subdirectory(digitus-train)
add_subdirectory(digitus-traj-demo)
add_subdirectory(digitus-launch)
add_subdirectory(digitus-hand-emulator)
