#pragma once
// The exit-code rule of every Digitus tool and node (README, "Exit codes"):
//   0  ok
//   2  bad input or usage: the command line, a configuration, a file, a model, data
//   1  a failure at run time: a result that is not finite, a middleware or device failure
// Every main parses its command line with parse_command_line and runs its body in
// run_main, so the rule and the message style ("<tool>: error: <what>") are the same
// everywhere.
#include <cstdio>
#include <exception>
#include <new>
#include <string>

#include <CLI/CLI.hpp>

#include "digitus/common/error.hpp"

namespace digitus {

inline constexpr int kExitOk = 0;
inline constexpr int kExitRunTime = 1;
inline constexpr int kExitBadInput = 2;

/// The exit code of an exception: RunTimeError (and anything not a digitus::Error) is a
/// failure at run time; every other digitus::Error is bad input.
inline int exit_code_of(const std::exception& e) {
  if (dynamic_cast<const RunTimeError*>(&e) != nullptr) return kExitRunTime;
  if (dynamic_cast<const Error*>(&e) != nullptr) return kExitBadInput;
  return kExitRunTime;
}

/// A CLI11 check for a count or id: an integer >= 0 ("--ticks -3" would wrap to 2^64 - 3).
inline CLI::Validator non_negative() {
  return CLI::Validator(
      [](std::string& s) {
        return s.find_first_not_of(" \t") != std::string::npos &&
                       s[s.find_first_not_of(" \t")] == '-'
                   ? std::string("must be >= 0, got " + s)
                   : std::string();
      },
      "INT >= 0");
}

/// Parses argv into app. Returns -1 to go on; otherwise the code to exit with at once:
/// 0 after --help (printed), 2 after a usage error (printed as "<tool>: error: ..." with a
/// pointer to --help).
inline int parse_command_line(CLI::App& app, int argc, char** argv, const char* tool) {
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::CallForHelp& e) {
    (void)app.exit(e);
    return kExitOk;
  } catch (const CLI::CallForAllHelp& e) {
    (void)app.exit(e);
    return kExitOk;
  } catch (const CLI::CallForVersion& e) {
    (void)app.exit(e);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "%s: error: %s\nRun with --help for the options.\n", tool, e.what());
    return kExitBadInput;
  }
}

/// Runs body() and maps what escapes it by the rule, printing "<tool>: error: <what>".
template <class Body>
int run_main(const char* tool, Body&& body) noexcept {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: error: out of memory\n", tool);
    return kExitRunTime;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", tool, e.what());
    return exit_code_of(e);
  } catch (...) {
    std::fprintf(stderr, "%s: error: unknown exception\n", tool);
    return kExitRunTime;
  }
}

}  // namespace digitus
