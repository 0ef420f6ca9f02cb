# Processes and the bus they talk over. nodes/bus is the only code that includes a DDS header.
add_subdirectory(bus)
