#include "sim_io/app/CliArgs.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>

namespace slipnav::app {

CliArgs::CliArgs(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    if (a.rfind("--", 0) == 0) {
      const auto eq = a.find('=');
      if (eq != std::string::npos) {
        keys_.push_back(a.substr(0, eq));
        values_.push_back(a.substr(eq + 1));
      } else if (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) {
        keys_.push_back(a);
        values_.push_back(argv[++i]);
      } else {
        keys_.push_back(a);
        values_.push_back("");
      }
    } else {
      positional_.push_back(a);
    }
  }
}

std::string CliArgs::get(const std::string& key, const std::string& fallback) {
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key) return values_[i];
  }
  return fallback;
}

std::string CliArgs::require(const std::string& key) {
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    if (keys_[i] == key && !values_[i].empty()) return values_[i];
  }
  std::fprintf(stderr, "slipnav: missing required option %s\n", key.c_str());
  ok_ = false;
  return "";
}

double CliArgs::get_double(const std::string& key, double fallback) {
  const std::string v = get(key, "");
  if (v.empty()) return fallback;
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (end == v.c_str() || *end != '\0') {
    std::fprintf(stderr, "slipnav: option %s expects a number, got '%s'\n", key.c_str(), v.c_str());
    ok_ = false;
    return fallback;
  }
  return d;
}

long long CliArgs::get_int(const std::string& key, long long fallback) {
  const std::string v = get(key, "");
  if (v.empty()) return fallback;
  char* end = nullptr;
  const long long n = std::strtoll(v.c_str(), &end, 10);
  if (end == v.c_str() || *end != '\0') {
    std::fprintf(stderr, "slipnav: option %s expects an integer, got '%s'\n", key.c_str(), v.c_str());
    ok_ = false;
    return fallback;
  }
  return n;
}

bool CliArgs::has(const std::string& flag) {
  for (const auto& k : keys_) {
    if (k == flag) return true;
  }
  return false;
}

bool make_dirs(const std::string& path) {
  if (path.empty()) return false;
  std::string partial;
  for (std::size_t i = 0; i <= path.size(); ++i) {
    if (i == path.size() || path[i] == '/') {
      if (!partial.empty() && mkdir(partial.c_str(), 0755) != 0 && errno != EEXIST) return false;
    }
    if (i < path.size()) partial += path[i];
  }
  return true;
}

}  // namespace slipnav::app
