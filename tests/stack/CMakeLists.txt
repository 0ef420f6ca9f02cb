# Stack tests (gateway + plant). Unit tests drive the node classes over the fake bus;
# multi-process tests start the real executables, each on its own domain id (100..129 are
# this folder's), loopback-only, in a private network namespace when root (run_stack.sh).
digitus_add_catch_test(test_stack_gateway
  SOURCES test_gateway_core.cpp test_gateway_node.cpp
  LIBS digitus::gateway
  LABELS unit)
digitus_add_catch_test(test_stack_plant
  SOURCES test_plant_node.cpp
  LIBS digitus::plant_node
  LABELS unit)
