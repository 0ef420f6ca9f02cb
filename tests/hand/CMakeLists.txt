# The Ability Hand backend (docs/hardware.md): the codec against hand-built frames (unit), the
# backend against digitus-hand-emulator over a real pty in every fault case.
digitus_add_catch_test(test_hand_codec
  SOURCES test_hand_codec.cpp
  LIBS digitus::ability_hand
  LABELS unit)
