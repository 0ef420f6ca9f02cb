#include "board_cli.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "digitus/common/error.hpp"

namespace digitus::launch {

namespace fs = std::filesystem;

void add_board_options(CLI::App& app, BoardCli& b) {
  app.add_option("--board", b.board,
                 "with --emit/--install: the board (a key of the manifest's boards:) whose files "
                 "to write (docs/deploy.md)");
  app.add_option("--emit", b.emit_dir,
                 "write the board's files to DIR: etc/ (env files, node configs, dds/, "
                 "board.yaml) and units/ (systemd)");
  app.add_option("--install", b.install_root,
                 "put the board's files under ROOT (ROOT/etc/digitus, ROOT/etc/systemd/system) "
                 "and enable its units there (systemctl --root)");
  app.add_option("--etc-dir", b.paths.etc_dir, "the board's config folder written into the files")
      ->capture_default_str();
  app.add_option("--unit-dir", b.paths.unit_dir, "the board's systemd unit folder")
      ->capture_default_str();
  app.add_option("--bin-dir", b.paths.bin_dir, "where bare executable names resolve on the board")
      ->capture_default_str();
  app.add_option("--state-dir", b.paths.state_dir,
                 "${OUT_DIR} on the board (models, logs) unless --out-dir is given")
      ->capture_default_str();
}

void check_board_options(const BoardCli& b) {
  if (!b.active() && (!b.emit_dir.empty() || !b.install_root.empty()))
    throw ConfigError("--emit and --install need --board NAME");
  if (b.active() && b.emit_dir.empty() && b.install_root.empty())
    throw ConfigError("--board needs --emit DIR or --install ROOT");
  for (const auto* p : {&b.paths.etc_dir, &b.paths.unit_dir, &b.paths.bin_dir, &b.paths.state_dir})
    if (!fs::path(*p).is_absolute())
      throw ConfigError("--etc-dir/--unit-dir/--bin-dir/--state-dir '" + *p +
                        "' must be an absolute path (it is written into the board's files)");
}

namespace {
std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw FileError("cannot read '" + p.string() + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// deploy/systemd: installed beside the program (../share/digitus/systemd), else the source tree.
fs::path systemd_dir(const std::string& argv0) {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  const fs::path installed = (ec ? fs::path(argv0) : exe).parent_path() / ".." / "share" /
                             "digitus" / "systemd";
  if (fs::exists(installed / "digitus@.service")) return installed;
  const fs::path source = fs::path(DIGITUS_LAUNCH_SOURCE_DIR) / "deploy" / "systemd";
  if (fs::exists(source / "digitus@.service")) return source;
  throw FileError("the unit template digitus@.service is in neither '" + installed.string() +
                  "' nor '" + source.string() + "'");
}
}  // namespace

int run_board(const Manifest& m, const BoardCli& b, const std::string& argv0) {
  const fs::path sd = systemd_dir(argv0);
  const BoardFiles files = emit_board(m, b.board, b.paths, read_text(sd / "digitus@.service"),
                                      read_text(sd / "digitus.target"));
  for (const auto& n : files.notes) std::cout << "[launch] note: " << n << '\n';
  if (!b.emit_dir.empty()) {
    write_board_files(files, b.emit_dir);
    std::cout << "[launch] board '" << b.board << "': " << files.files.size() << " files in "
              << b.emit_dir << " (etc/ -> " << b.paths.etc_dir << ", units/ -> "
              << b.paths.unit_dir << ")\n";
  }
  if (!b.install_root.empty()) {
    install_board_files(files, b.paths, b.install_root);
    std::cout << "[launch] board '" << b.board << "': installed under " << b.install_root
              << ", enabled:";
    for (const auto& u : files.units) std::cout << ' ' << u;
    std::cout << '\n';
  }
  return 0;
}

}  // namespace digitus::launch
