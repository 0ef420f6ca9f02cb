# digitus-topic: list / echo / hz / pub on either vendor.
add_executable(digitus-topic main.cpp)
target_link_libraries(digitus-topic PRIVATE digitus::bus digitus::warnings)
install(TARGETS digitus-topic)
