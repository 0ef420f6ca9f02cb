#pragma once
// One board's files from a deploy manifest (`digitus-launch MANIFEST --board NAME --emit DIR`,
// docs/deploy.md): its node configs, the env files and systemd units of deploy/systemd, the
// DDS XML of its vendors (unicast discovery to the peer boards, multicast off) and a manifest
// of only this board's nodes for digitus-launch (the tests and one-off runs).
#include <string>
#include <vector>

#include "digitus/launch/manifest.hpp"

namespace digitus::launch {

/// Where the files live on the board (the paths written into them).
struct BoardPaths {
  std::string etc_dir = "/etc/digitus";          ///< env files, node configs, dds/, board.yaml
  std::string unit_dir = "/etc/systemd/system";  ///< the units and their drop-ins
  std::string bin_dir = "/usr/bin";              ///< bare executable names resolve here
  std::string state_dir = "/var/lib/digitus";    ///< ${OUT_DIR}: models, logs (made by the units)
};

/// One emitted file. `path` is relative to its base: "etc/<name>" lands in etc_dir,
/// "units/<name>" in unit_dir.
struct EmittedFile {
  std::string path;
  std::string text;
  bool secret = false;  ///< a private key: written readable by its owner only (0600)
};

struct BoardFiles {
  std::vector<EmittedFile> files;
  std::vector<std::string> units;  ///< units to enable, start order (digitus@<node>.service...)
  std::vector<std::string> notes;  ///< what could not be carried over (cross-board depends_on)
};

/// The nodes of board `board`: those with `board: NAME`, and the board-less ones (set-up steps:
/// a model design, a training) that one of them depends on, directly or through other
/// board-less nodes. Manifest (start) order.
std::vector<const NodeSpec*> board_nodes(const Manifest& m, const std::string& board);

/// Cyclone DDS 0.10 XML for a board at `self` with `peers` (self included): that address as the
/// only interface, multicast off, unicast discovery to every peer (DDS-NOTES.md).
std::string cyclonedds_board_xml(const std::string& self, const std::vector<std::string>& peers);
/// Fast DDS 2.9 XML, same: builtin transports off, UDPv4 on `self` only, unicast locators,
/// initial peers = `peers`, maxInitialPeersRange 20.
std::string fastdds_board_xml(const std::string& self, const std::vector<std::string>& peers);

/// Everything board `board` needs. With the manifest's `security:` on, also every bus node's
/// DDS Security credentials from the digitus-pki directory (and the monitor's, when there),
/// under etc/security/<node>/, and each node's `--security` flag (docs/security.md). `unit_template` is deploy/systemd/digitus@.service,
/// `target_unit` deploy/systemd/digitus.target (their /etc/digitus becomes paths.etc_dir).
/// Throws ConfigError naming the manifest, board and node for what cannot be emitted: an
/// unknown board, a board without an IPv4 address, an argument a unit cannot carry
/// (whitespace, quotes, '$', '\', '`', glob characters), a vendor it has no XML for.
BoardFiles emit_board(const Manifest& m, const std::string& board, const BoardPaths& paths,
                      const std::string& unit_template, const std::string& target_unit);

/// Writes `files` below `dir` (etc/..., units/...), creating folders. FileError on failure.
void write_board_files(const BoardFiles& files, const std::string& dir);

/// Puts `files` under `root` (root + etc_dir, root + unit_dir) and enables the units there with
/// `systemctl --root=ROOT enable` (systemd need not run). RunTimeError when systemctl fails.
void install_board_files(const BoardFiles& files, const BoardPaths& paths,
                         const std::string& root);

}  // namespace digitus::launch
