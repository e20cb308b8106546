// `slipnav lwpr-eval`: train and test our LWPR on CSV data sets (or the paper's cross data).
#include "sim_io/slip_tools/LwprEval.hpp"

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>

#include "components/lwpr/CrossFunction.hpp"
#include "sim_io/app/Dirs.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/ground/GroundWriters.hpp"

namespace slipnav::ground {

bool read_csv_dataset(const std::string& path, Dataset& out, std::string* error) {
  out = Dataset{};
  std::ifstream in(path);
  if (!in) {
    if (error != nullptr) *error = "cannot open " + path;
    return false;
  }
  std::string line;
  if (!std::getline(in, line)) {
    if (error != nullptr) *error = path + ": empty file (a header line is required)";
    return false;
  }
  int columns = 1;
  for (char ch : line) columns += ch == ',' ? 1 : 0;
  if (columns < 2 || columns - 1 > kLwprMaxInputs) {
    if (error != nullptr) *error = path + ": need 2.." + std::to_string(kLwprMaxInputs + 1) + " columns, header has " + std::to_string(columns);
    return false;
  }
  out.n_in = columns - 1;
  std::size_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line == "\r") continue;
    const char* p = line.c_str();
    for (int c = 0; c < columns; ++c) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p || !std::isfinite(v)) {
        if (error != nullptr) *error = path + ":" + std::to_string(row) + ": bad number in column " + std::to_string(c + 1);
        return false;
      }
      p = end;
      while (*p == ' ' || *p == '\r') ++p;
      if (c + 1 < columns) {
        if (*p != ',') {
          if (error != nullptr) *error = path + ":" + std::to_string(row) + ": expected " + std::to_string(columns) + " columns";
          return false;
        }
        ++p;
      } else if (*p != '\0') {
        if (error != nullptr) *error = path + ":" + std::to_string(row) + ": extra columns";
        return false;
      }
      if (c < out.n_in) {
        out.x.push_back(v);
      } else {
        out.y.push_back(v);
      }
    }
  }
  if (out.y.empty()) {
    if (error != nullptr) *error = path + ": no data rows";
    return false;
  }
  return true;
}

bool write_csv_dataset(const std::string& path, const Dataset& d, const std::vector<std::string>& header) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  for (std::size_t i = 0; i < header.size(); ++i) std::fprintf(f, "%s%s", i ? "," : "", header[i].c_str());
  std::fprintf(f, "\n");
  for (std::size_t i = 0; i < d.size(); ++i) {
    for (int j = 0; j < d.n_in; ++j) std::fprintf(f, "%.17g,", d.x[i * static_cast<std::size_t>(d.n_in) + static_cast<std::size_t>(j)]);
    std::fprintf(f, "%.17g\n", d.y[i]);
  }
  return std::fclose(f) == 0;
}

Dataset make_cross_training(std::uint64_t seed, int n, double sigma) {
  Dataset d;
  d.n_in = 2;
  d.x.resize(2 * static_cast<std::size_t>(n));
  d.y.resize(static_cast<std::size_t>(n));
  cross::Rng rng(seed);
  cross::training(rng, n, sigma, d.x.data(), d.y.data());
  return d;
}

Dataset make_cross_test() {
  Dataset d;
  d.n_in = 2;
  d.x.resize(2 * cross::kGrid * cross::kGrid);
  d.y.resize(cross::kGrid * cross::kGrid);
  cross::test_grid(d.x.data(), d.y.data());
  return d;
}

LwprEvalResult evaluate_lwpr(Lwpr& model, const Dataset& train, const Dataset& test, int epochs,
                             std::uint64_t shuffle_seed) {
  using Clock = std::chrono::steady_clock;  // ground tool: wall time only for the report
  LwprEvalResult r;
  const std::size_t n = train.size();
  const std::size_t nin = static_cast<std::size_t>(train.n_in);
  std::vector<std::size_t> idx(n);
  for (std::size_t i = 0; i < n; ++i) idx[i] = i;
  cross::Rng order(shuffle_seed);
  double update_total_ns = 0.0;
  std::size_t update_calls = 0;
  for (int e = 0; e < epochs; ++e) {
    for (std::size_t i = n; i > 1; --i) {
      const std::size_t j = static_cast<std::size_t>(order.next() % i);
      std::swap(idx[i - 1], idx[j]);
    }
    const auto t0 = Clock::now();
    for (std::size_t i : idx) (void)model.update(&train.x[i * nin], train.y[i]);
    update_total_ns += static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
    update_calls += n;
  }
  double mean = 0.0;
  for (double v : test.y) mean += v;
  mean /= static_cast<double>(test.size());
  double se = 0.0, var = 0.0;
  std::vector<LwprPrediction> preds(test.size());
  const auto t0 = Clock::now();
  for (std::size_t k = 0; k < test.size(); ++k) preds[k] = model.predict(&test.x[k * nin]);
  const double predict_total_ns = static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count());
  for (std::size_t k = 0; k < test.size(); ++k) {
    if (!preds[k].valid) ++r.invalid_predictions;
    const double err = (preds[k].valid ? preds[k].value : 0.0) - test.y[k];
    se += err * err;
    var += (test.y[k] - mean) * (test.y[k] - mean);
  }
  r.mse = se / static_cast<double>(test.size());
  r.nmse = var > 0.0 ? se / var : 0.0;
  r.receptive_fields = model.field_count();
  r.fields_refused = model.fields_refused();
  r.update_ns = update_calls ? update_total_ns / static_cast<double>(update_calls) : 0.0;
  r.predict_ns = test.size() ? predict_total_ns / static_cast<double>(test.size()) : 0.0;
  return r;
}

}  // namespace slipnav::ground

namespace slipnav::app {

namespace {

struct LwprEvalOptions {
  std::string out, train, test;
  bool cross = false;
  LwprConfig cfg;
  long long epochs = 20, max_fields = 1000, seed = 1;
};

int lwpr_eval(const CLI::App& cmd, const LwprEvalOptions& o) {
  const std::string& out = o.out;
  const bool use_cross = o.cross;
  if (!use_cross && (o.train.empty() || o.test.empty())) return refuse_usage(cmd, "give --train and --test, or --cross");
  const std::string train_path = use_cross ? out + "/cross_train.csv" : o.train;
  const std::string test_path = use_cross ? out + "/cross_test.csv" : o.test;
  LwprConfig cfg = o.cfg;
  const long long epochs = o.epochs;
  const long long max_fields = o.max_fields;
  const long long seed = o.seed;
  LwprConfig probe = cfg;  // the settings given, checked before anything is written
  probe.n_in = 1;
  if (!ok(Lwpr::validate(probe))) return refuse_usage(cmd, "invalid LWPR settings (see Lwpr::validate)");
  if (!make_dirs(out)) {
    std::fprintf(stderr, "slipnav lwpr-eval: cannot create %s: %s\n", out.c_str(), std::strerror(errno));
    return 1;
  }
  if (use_cross) {
    const ground::Dataset tr = ground::make_cross_training(static_cast<std::uint64_t>(seed));
    const ground::Dataset te = ground::make_cross_test();
    if (!ground::write_csv_dataset(train_path, tr, {"x1", "x2", "y"}) ||
        !ground::write_csv_dataset(test_path, te, {"x1", "x2", "y"})) {
      std::fprintf(stderr, "slipnav lwpr-eval: cannot write the cross data into %s\n", out.c_str());
      return 1;
    }
  }
  ground::Dataset train, test;
  std::string error;
  if (!ground::read_csv_dataset(train_path, train, &error) || !ground::read_csv_dataset(test_path, test, &error)) {
    std::fprintf(stderr, "slipnav lwpr-eval: %s\n", error.c_str());
    return 1;
  }
  if (train.n_in != test.n_in) {
    std::fprintf(stderr, "slipnav lwpr-eval: train has %d inputs, test %d\n", train.n_in, test.n_in);
    return 1;
  }
  cfg.n_in = train.n_in;
  if (!ok(Lwpr::validate(cfg))) {
    std::fprintf(stderr, "slipnav lwpr-eval: the data's %d inputs are more than LWPR takes\n", cfg.n_in);
    return 1;
  }
  InitArena arena;
  Lwpr model;
  if (!arena.reserve(Lwpr::storage_bytes(static_cast<std::size_t>(max_fields))) ||
      !ok(model.init(cfg, arena, static_cast<std::size_t>(max_fields)))) {
    std::fprintf(stderr, "slipnav lwpr-eval: cannot reserve %lld receptive fields\n", max_fields);
    return 1;
  }
  const ground::LwprEvalResult r =
      ground::evaluate_lwpr(model, train, test, static_cast<int>(epochs), static_cast<std::uint64_t>(seed) + 1000);
  ground::JsonObject settings;
  settings.add("n_in", cfg.n_in).add("init_d", cfg.init_d).add("init_alpha", cfg.init_alpha).add("w_gen", cfg.w_gen)
      .add("w_prune", cfg.w_prune).add("penalty", cfg.penalty).add("init_lambda", cfg.init_lambda)
      .add("final_lambda", cfg.final_lambda).add("tau_lambda", cfg.tau_lambda).add("max_fields", static_cast<std::int64_t>(max_fields));
  ground::JsonObject m;
  m.add("nmse", r.nmse).add("mse", r.mse).add("receptive_fields", static_cast<std::uint64_t>(r.receptive_fields))
      .add("update_ns", r.update_ns).add("predict_ns", r.predict_ns).add("epochs", static_cast<std::int64_t>(epochs))
      .add("n_train", static_cast<std::uint64_t>(train.size())).add("n_test", static_cast<std::uint64_t>(test.size()))
      .add("invalid_predictions", static_cast<std::uint64_t>(r.invalid_predictions))
      .add("fields_refused", r.fields_refused).add("train", train_path).add("test", test_path)
      .add_raw("settings", settings.str(0));
  if (!m.write(out + "/metrics.json")) {
    std::fprintf(stderr, "slipnav lwpr-eval: cannot write %s/metrics.json\n", out.c_str());
    return 1;
  }
  std::printf("lwpr-eval: nMSE %.4f, %zu receptive fields, %zu invalid, update %.0f ns, predict %.0f ns -> %s/metrics.json\n",
              r.nmse, r.receptive_fields, r.invalid_predictions, r.update_ns, r.predict_ns, out.c_str());
  return 0;
}

}  // namespace

Job declare_lwpr_eval(CLI::App& cmd) {
  auto o = std::make_shared<LwprEvalOptions>();
  LwprConfig& c = o->cfg;
  cmd.add_option("--out", o->out, "output directory: metrics.json")->required();
  CLI::Option* cross = cmd.add_flag("--cross", o->cross, "the LWPR paper's cross function (data written into --out)");
  cmd.add_option("--train", o->train, "training CSV (inputs..., y)")->excludes(cross);
  cmd.add_option("--test", o->test, "test CSV, same columns")->excludes(cross);
  cmd.add_option("--epochs", o->epochs, "passes over the training set")->check(CLI::Range(1, 100000));
  cmd.add_option("--init-d", c.init_d, "initial distance metric of a new receptive field")->check(CLI::PositiveNumber);
  cmd.add_option("--init-alpha", c.init_alpha, "learning rate of the distance metric")->check(CLI::PositiveNumber);
  cmd.add_option("--w-gen", c.w_gen, "activation below which a new field is made, in (0,1)")->check(open_interval(0.0, 1.0));
  cmd.add_option("--penalty", c.penalty, "distance-metric regularisation")->check(CLI::NonNegativeNumber);
  cmd.add_option("--ridge", c.ridge, "shrinkage prior of every projection's regression (LwprConfig::ridge)")
      ->check(CLI::NonNegativeNumber);
  cmd.add_option("--max-fields", o->max_fields, "receptive-field capacity")->check(CLI::Range(1, 1000000));
  cmd.add_option("--seed", o->seed, "data and shuffling seed")->check(CLI::NonNegativeNumber);
  return [o, &cmd] { return lwpr_eval(cmd, *o); };
}

}  // namespace slipnav::app
