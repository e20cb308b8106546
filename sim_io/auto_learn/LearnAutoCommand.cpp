// `slipnav learn-auto --streams A,B,... --out MODELDIR --components K --supervision none|slip|labels
//  [--method gmm|mfa] [--latent-dims Q] [--psi-floor F] [--test C,D] [--seed N] [--restarts R] [--histogram-dims H] [--textons T] [--no-replay]
//  [--residual-starts 0|1] [--residual-seed-weight W] [--select predictive|joint|cv] [--cv-folds 5] [--anneal-iterations N]
//  [--max-iterations N] [--start-classes a+b,c,d] [--gate generative|discriminative] [--gate-prior L]
//  [--gate-generative-start 0|1]`
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "sim_io/app/Cli.hpp"
#include "sim_io/app/Commands.hpp"
#include "sim_io/auto_learn/LearnAuto.hpp"

namespace slipnav::app {

namespace {

std::vector<std::string> comma_list(const std::string& s) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= s.size()) {
    const std::size_t end = s.find(',', start);
    const std::string item = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!item.empty()) out.push_back(item);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

}  // namespace

Job declare_learn_auto(CLI::App& cmd) {
  struct Options {
    std::string streams, test, supervision = "slip", select = "predictive", gate = "generative";
    bool no_replay = false;
    auto_learn::LearnAutoOptions learn;
  };
  auto o = std::make_shared<Options>();
  cmd.add_option("--streams", o->streams, "training stream directories, comma-separated")->required();
  cmd.add_option("--out", o->learn.out_dir, "model directory to write (replay --models)")->required();
  cmd.add_option("--test", o->test, "held-out stream directories, comma-separated");
  cmd.add_option("--components", o->learn.em.components, "mixture components K")->check(CLI::Range(1, 8));
  cmd.add_option("--supervision", o->supervision, "none | slip | labels")->check(one_of({"none", "slip", "labels"}));
  cmd.add_option("--method", o->learn.method,
                 "gmm (chapter 3: Gaussians over 3 principal components + colour) or mfa (chapter 4: factor analysers "
                 "over the full feature vector, monotone slip curves)")
      ->check(one_of({"gmm", "mfa"}));
  cmd.add_option("--latent-dims", o->learn.em.latent_dims, "mfa: latent dimensions per factor analyser")
      ->check(CLI::Range(1, 4));
  cmd.add_option("--psi-floor", o->learn.em.psi_floor, "mfa: noise variance floor (standardised features)")
      ->check(CLI::Range(1e-6, 10.0));
  cmd.add_option("--seed", o->learn.em.seed, "EM restarts' seed");
  cmd.add_option("--restarts", o->learn.em.restarts, "EM restarts")->check(CLI::Range(1, 1000));
  cmd.add_option("--anneal-iterations", o->learn.em.anneal_iterations,
                 "slip: iterations over which the slip term's weight ramps up to 1 (vision starts)")
      ->check(CLI::Range(1, 1000));
  cmd.add_option("--residual-starts", o->learn.em.residual_starts,
                 "slip: half the restarts start from one curve's slip residual, unannealed (1) or none (0)");
  cmd.add_option("--residual-seed-weight", o->learn.em.residual_seed_weight,
                 "slip: the residual's scale in the joint vision+residual seed (0: sqrt of the feature dimension)")
      ->check(CLI::Range(0.0, 100.0));
  cmd.add_option("--select", o->select,
                 "slip: winning restart by predictive (vision-only), joint, or cross-validated predictive likelihood "
                 "(cv: held-out blocks of the training examples; gmm only)")
      ->check(one_of({"predictive", "joint", "cv"}));
  cmd.add_option("--cv-folds", o->learn.em.cv_folds, "--select cv: contiguous blocks of training examples")
      ->check(CLI::Range(2, 20));
  cmd.add_option("--max-iterations", o->learn.em.max_iterations, "EM iterations per restart (0: the start's own fit)")
      ->check(CLI::Range(0, 10000));
  cmd.add_option("--start-classes", o->learn.start_classes,
                 "diagnostic: restart 0 starts from the true classes grouped into components, e.g. "
                 "soil+gravel,loose-sand,crusted-sand (component per comma, classes joined by +)");
  cmd.add_option("--gate", o->gate,
                 "slip, gmm: P(j|x) from the Gaussian mixture fitted for the joint likelihood (generative) or a "
                 "softmax gate fitted for the predictive likelihood of the slip (discriminative, docs/slip.md §7)")
      ->check(one_of({"generative", "discriminative"}));
  cmd.add_option("--gate-prior", o->learn.em.gate_prior,
                 "discriminative gate: precision of the Gaussian prior on its weights (standardised features)")
      ->check(CLI::Range(0.0, 1e6));
  cmd.add_option("--gate-generative-start", o->learn.em.gate_generative_start,
                 "discriminative gate: one more start from the generative fit's responsibilities (1) or not (0)");
  cmd.add_option("--cov-prior", o->learn.em.cov_prior_examples,
                 "covariance shrinkage toward the pooled covariance, in examples (0: none)")
      ->check(CLI::Range(0.0, 1e6));
  cmd.add_option("--histogram-dims", o->learn.histogram_dims, "principal components of the feature vector")
      ->check(CLI::Range(1, 5));
  cmd.add_option("--textons", o->learn.textons, "texton dictionary size (k-means, no labels)")->check(CLI::Range(8, 1024));
  cmd.add_flag("--no-replay", o->no_replay, "skip the held-out replays (no slip_x_rmse_pct)");
  return [o] {
    auto_learn::LearnAutoOptions l = o->learn;
    l.train_streams = comma_list(o->streams);
    l.test_streams = comma_list(o->test);
    l.replay_test = !o->no_replay;
    (void)auto_learn::parse_supervision(o->supervision, l.em.supervision);
    l.em.select = o->select == "joint" ? auto_learn::EmConfig::Select::Joint
                  : o->select == "cv"  ? auto_learn::EmConfig::Select::CrossValidated
                                       : auto_learn::EmConfig::Select::Predictive;
    l.em.gate = o->gate == "discriminative" ? auto_learn::EmConfig::Gate::Discriminative
                                            : auto_learn::EmConfig::Gate::Generative;
    auto_learn::LearnAutoReport rep;
    std::string err;
    if (!auto_learn::learn_auto(l, rep, &err)) {
      std::fprintf(stderr, "slipnav: learn-auto: %s\n", err.c_str());
      return kExitFailed;
    }
    std::printf("slipnav: learn-auto: %s; models and metrics.json in %s\n", rep.summary.c_str(), l.out_dir.c_str());
    return kExitOk;
  };
}

}  // namespace slipnav::app
