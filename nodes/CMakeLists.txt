# Processes and the bus they talk over. nodes/bus is the only code that includes a DDS header.
add_subdirectory(bus)
add_subdirectory(runtime)
add_subdirectory(plant)
add_subdirectory(gateway)
add_subdirectory(trajectory)
add_subdirectory(finger)
add_subdirectory(emg_source)
add_subdirectory(intent)
