#pragma once
// digitus-launch's --board/--emit/--install (docs/deploy.md): the options and what they do.
#include <string>

#include <CLI/CLI.hpp>

#include "digitus/launch/board_emit.hpp"
#include "digitus/launch/manifest.hpp"

namespace digitus::launch {

struct BoardCli {
  std::string board, emit_dir, install_root;
  BoardPaths paths;
  [[nodiscard]] bool active() const { return !board.empty(); }
};

/// Adds --board, --emit, --install, --etc-dir, --unit-dir, --bin-dir, --state-dir to `app`.
void add_board_options(CLI::App& app, BoardCli& b);
/// Checks the combination (BadInput-style ConfigError): --emit/--install need --board and
/// --board needs one of them.
void check_board_options(const BoardCli& b);
/// Emits (and installs) board b.board of `m`; prints what it wrote. Returns the exit code.
int run_board(const Manifest& m, const BoardCli& b, const std::string& argv0);

}  // namespace digitus::launch
