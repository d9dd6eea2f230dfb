// awj/io/cli.hpp: command-line options for the examples, validated with clear errors. Parsing
// and conversion are CLI11's (Debian libcli11-dev); this header adds awj's error contract and
// the --help format.
//
//   awj::io::cli args(argc, argv, "nozzle_mixing: coupled SPH-DEM run of the Table 1 nozzle");
//   double p_MPa = args.number("--pressure-MPa", 360.0, "water pressure", 1.0, 700.0);
//   bool quick   = args.flag("--quick", "small CI-sized run");
//   auto out     = args.text("--out", "out/nozzle_mixing", "output folder");
//   if (args.finish()) return 0;   // prints --help and returns true when asked for help
//
// Options are "--name value" or "--name=value"; the last occurrence of an option wins. A value
// may not begin with "--" (that is the next option: the value is missing), so "-5" is a value.
// An unknown option, a missing or unparsable value, a value outside its range or list, a value
// given to a flag, or an argument that is not an option throws awj::invalid_argument naming the
// option, its value and the valid range.
//
// Each declaration returns its value at once (a default may depend on an option declared
// before it), so the command line is parsed again by CLI11 after each declaration, the options
// declared so far known and the rest kept as extras; finish() then refuses the extras. The
// --help text is awj's own: one line per option with its default and range, the format the
// examples' bad-option test reads (examples/bad_options.cmake).
//
// Header-only by default. A program of several translation units can compile the parser once
// (CLI11's code is most of an example's object code): define AWJ_CLI_COMPILED for every unit and
// compile one unit that includes <awj/io/cli_impl.hpp> (CMake: link the project's object library
// awj_cli_compiled, as the examples and benchmarks do).
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "../core/errors.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace awj::io {

class cli {
 public:
  cli(int argc, const char* const* argv, std::string description);
  ~cli();
  cli(const cli&) = delete;
  cli& operator=(const cli&) = delete;

  /// A number option with a default and a closed valid range.
  double number(const std::string& name, double def, const std::string& help, double lo, double hi);
  /// An integer option.
  long long integer(const std::string& name, long long def, const std::string& help, long long lo, long long hi);
  /// A text option (paths, names). If `choices` is not empty the value must be one of them.
  std::string text(const std::string& name, const std::string& def, const std::string& help,
                   const std::vector<std::string>& choices = {});
  /// A flag (present or not); it takes no value.
  bool flag(const std::string& name, const std::string& help);
  /// Call after declaring every option. Rejects unknown options and stray arguments; prints
  /// usage and returns true when --help was given (the caller then exits).
  bool finish() const;

 private:
  CLI::Option* declare(const std::string& name);
  /// Parses the command line again with option `o` known; nullptr when `o` was not given, else
  /// its value's text. A value CLI11 refuses (missing, outside its range or list) is refused here
  /// with `range`.
  const std::string* value_of(CLI::Option* o, const std::string& name, const std::string& range);
  void parse(CLI::Option* o, const std::string& range);
  std::string description_, usage_;
  std::vector<std::string> argv_reversed_;
  std::unique_ptr<CLI::App> app_;
  CLI::Option* help_ = nullptr;
};

/// The checkpoint and restart options every long-running example takes, declared in one call
/// (docs/reliability.md): --checkpoint-every N (steps between checkpoints
/// <out>/checkpoint-<step>.ckpt; 0: only on SIGINT/SIGTERM), --restart FILE (continue from a
/// checkpoint, the same scene options) and --stop-after-steps N (stop after that global step with
/// a final checkpoint; 0: run to the end).
struct restart_options {
  long long checkpoint_every = 0;
  std::string restart;
  long long stop_after_steps = 0;
};
inline restart_options restart_cli(cli& args) {
  restart_options r;
  r.checkpoint_every = args.integer("--checkpoint-every", 0, "steps between checkpoints <out>/checkpoint-<step>.ckpt (0: only on SIGINT/SIGTERM)", 0, 1LL << 40);
  r.restart = args.text("--restart", "", "checkpoint file to continue from (same scene options)");
  r.stop_after_steps = args.integer("--stop-after-steps", 0, "stop after this global step with a final checkpoint (0: run to the end)", 0, 1LL << 40);
  return r;
}
/// The same into a case's fields checkpoint_every, restart and stop_after_steps.
template <class Case>
void restart_cli(cli& args, Case& c) {
  const restart_options r = restart_cli(args);
  c.checkpoint_every = r.checkpoint_every;
  c.restart = r.restart;
  c.stop_after_steps = r.stop_after_steps;
}

}  // namespace awj::io

#ifndef AWJ_CLI_COMPILED
#include "cli_impl.hpp"
#endif
