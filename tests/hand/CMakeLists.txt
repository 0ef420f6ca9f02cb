# The Ability Hand backend (docs/hardware.md): the codec against hand-built frames (unit), the
# backend against digitus-hand-emulator over a real pty in every fault case.
digitus_add_catch_test(test_hand_codec
  SOURCES test_hand_codec.cpp
  LIBS digitus::ability_hand
  LABELS unit)
# Over a real pty with the emulator in-process (wall clock, about 5 s): label hand, not unit.
digitus_add_catch_test(test_hand_backend
  SOURCES test_hand_backend.cpp
  LIBS digitus::gateway digitus::hand_emulator digitus_test_support
  LABELS hand)
digitus_add_catch_test(test_hand_no_alloc
  SOURCES test_hand_no_alloc.cpp
  LIBS digitus::gateway digitus::hand_emulator digitus_test_alloc
  LABELS hand)
