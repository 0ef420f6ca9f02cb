digitus_add_catch_test(test_plant_sim
  SOURCES test_finger_physics.cpp test_encoder.cpp test_hand_params.cpp
  LIBS digitus::plant_sim
  LABELS unit)
# Own executable: it replaces the global operator new to count allocations.
digitus_add_catch_test(test_plant_sim_realtime
  SOURCES test_no_alloc.cpp
  LIBS digitus_test_alloc digitus::plant_sim
  LABELS unit)
