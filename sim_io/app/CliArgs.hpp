#pragma once
// Tiny command-line option reader for the slipnav subcommands (ground side).
//   CliArgs a(argc, argv); auto out = a.get("--out", "default"); if (!a.ok()) return 2;
// Accepts "--key value" and "--key=value"; flags with has(). Unknown or malformed values are
// reported on stderr and make ok() false.
#include <string>
#include <vector>

namespace slipnav::app {

class CliArgs {
 public:
  CliArgs(int argc, char** argv);
  std::string get(const std::string& key, const std::string& fallback);
  std::string require(const std::string& key);  // missing → error
  double get_double(const std::string& key, double fallback);
  long long get_int(const std::string& key, long long fallback);
  bool has(const std::string& flag);
  const std::vector<std::string>& positional() const { return positional_; }
  bool ok() const { return ok_; }

 private:
  std::vector<std::string> keys_;
  std::vector<std::string> values_;
  std::vector<std::string> positional_;
  bool ok_ = true;
};

// mkdir -p. Returns false on failure (errno set).
bool make_dirs(const std::string& path);

}  // namespace slipnav::app
