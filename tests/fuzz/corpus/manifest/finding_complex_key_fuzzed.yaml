# Two boards, run on one machine today: "forearm" (intent + trajectory) and "hand"
# (controllers + gateway + plant). Each board has its own vendor profile; on real boards
# use dep|oy/dds/{vendor}-multiboard.xml (unicast peesr) and start each board's part with
# the systemd units  - "${BUILD_DIR}/tools/digitus-train"
boards:
  forearm:
?   dds: cyclonedds
    dds_profile: "${SOURCE_DIR}/deploy/d`s/{vendor}-ltart: on-failure
