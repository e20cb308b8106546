#pragma once
// Learning terrain from automatic supervision (thesis chapter 3, ALGORITHMS.md §6), ground side.
// Each example i has low-dimensional visual features x_i, the slope y_i (pitch along the heading,
// degrees) and the slip z_i measured on arrival (percent); its terrain label j is hidden.
//   x | j ~ N(μ_j, Σ_j), π_j;   z | y, j ~ N(f(y; θ_j), σ_j²),  f from auto_terrain::slip_basis.
// EM: E-step r_ij ∝ π_j N(x_i; μ_j, Σ_j) N(z_i; f(y_i; θ_j), σ_j²) (the slip factor only with
// Supervision::Slip); M-step weighted means/covariances, weighted ridge least squares for θ_j,
// weighted residual variance for σ_j². Supervision::None clusters on vision alone and fits the
// slip curves afterwards with the vision responsibilities; Supervision::Labels takes r_ij from the
// true labels (the human-label baseline). Several restarts (k-means++ seeding from a splitmix64
// seed: deterministic). With slip the vision starts ramp the slip term's weight up to 1 over the
// first anneal_iterations (a continuation from the vision partition), the residual starts
// (EmConfig::residual_starts) run at full weight from a clustering of what one slip curve leaves
// unexplained, and the winning restart is the one that best predicts the training slip from
// vision alone (predictive log-likelihood; EmConfig::select); without slip the best final
// log-likelihood wins.
// Regularisation (documented in docs/slip.md): covariance + cov_floor·I (features standardised
// to unit spread); σ_j ≥ min_sigma_pct; ridge λ on the non-constant θ; a component whose weight
// falls below min_component_examples is re-seeded at the worst-explained example (counted), at most
// max_reseeds times per restart (Gate::Discriminative drops it instead: K effective < K). Bad input (non-finite values, fewer than min_examples_per_component
// · K examples, K out of range) is refused with a message, never a NaN model.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "components/auto_terrain/AutoTerrainModel.hpp"

namespace slipnav::auto_learn {

enum class Supervision { None, Slip, Labels };
const char* supervision_name(Supervision s);
bool parse_supervision(const std::string& name, Supervision& out);

struct EmData {
  Eigen::MatrixXd x;              // n x d
  std::vector<double> pitch_deg;  // n
  std::vector<double> slip_pct;   // n
  std::vector<int> label;         // n true class ids (Labels supervision, scoring), -1 unknown
};

struct EmConfig {
  int components = 3;
  Supervision supervision = Supervision::Slip;
  int restarts = 8;
  int max_iterations = 300;
  double tolerance = 1e-8;  // relative change of the log-likelihood
  std::uint64_t seed = 1;
  double cov_floor = 1e-3;
  double cov_prior_examples = 0.0;  // Σ_j shrunk toward the pooled covariance, worth this many examples (docs/slip.md §7)
  double min_sigma_pct = 0.5;
  double ridge = 1.0;
  int min_examples_per_component = 5;
  int max_reseeds = 20;
  int anneal_iterations = 20;  // Slip: the slip term's weight ramps 1/20 .. 1 over these
  // Slip: restarts 2 and 3 of every four start from the slip left over by one curve for all
  // examples (residual) instead of vision alone, at full slip weight (no anneal): 2 seeds on
  // vision and the residual jointly, 3 on the residual alone (docs/slip.md §7).
  bool residual_starts = false;
  double residual_seed_weight = 0;  // residual's scale in the joint seed (0: sqrt(d), as all of vision)
  // Slip: the winning restart. Predictive: the best training-slip prediction from vision alone;
  // Joint: the highest joint (vision + slip) log-likelihood of the training data; CrossValidated:
  // the best predictive log-likelihood of held-out training examples (cv_folds contiguous blocks
  // of the examples, each predicted by the restart's start refitted without it; fit_em only).
  enum class Select { Predictive, Joint, CrossValidated } select = Select::Predictive;
  int cv_folds = 5;
  // Diagnostic start (docs/slip.md §7): when not empty, restart 0 starts from the true classes,
  // class c in component start_classes[c] (-1: that class's examples start nowhere: refused), at
  // full slip weight. Tells a search problem (a better optimum EM never reaches) from a model one.
  std::vector<int> start_classes;
  // Slip, fit_em: how P(j | x) is learned (docs/slip.md §7, "A gate trained for the predictive
  // likelihood"). Generative: the Gaussian mixture's posterior, fitted with the slip for the joint
  // likelihood p(x, z | y). Discriminative: a mixture of experts, g_j(x) = softmax_j(w_j·x + b_j)
  // fitted for the conditional likelihood Σ_i log Σ_j g_j(x_i) N(z_i; f_j(y_i), σ_j²) − gate_prior/2 Σ|w_j|²
  // − Σ_j ridge|θ_j'|²/(2σ_j²) (the chapter-3 ridge as its conjugate prior) by generalised EM
  // (gate: at most gate_newton_steps checked Newton steps per M-step; experts: the weighted ridge
  // least squares, then σ_j² = (weighted residual sum of squares + ridge|θ_j'|²)/Σ_i h_ij: exact
  // coordinate ascent, each checked). Written to the flight file as the tied-covariance Gaussian posterior it
  // equals: μ_j = w_j, Σ = I, log π_j = b_j + |w_j|²/2 − logsumexp.
  enum class Gate { Generative, Discriminative } gate = Gate::Generative;
  double gate_prior = 0.01;  // precision of the Gaussian prior on each w_j (standardised features; chosen on the development sets with --histogram-dims 1, docs/slip.md §7)
  int gate_newton_steps = 5;
  bool gate_generative_start = true;  // Discriminative: one more start, the generative fit's responsibilities
  bool monotone = false;       // slip curve non-decreasing in pitch (fit_mfa sets it: chapter 4)
  int latent_dims = 2;         // fit_mfa: q, latent dimensions per factor analyser
  double psi_floor = 0.05;     // fit_mfa: noise variance floor on the standardised features
  int label_iterations = 100;  // fit_mfa with Labels: factor-analyser EM steps at fixed responsibilities
};

struct EmComponent {
  double weight = 0;
  Eigen::VectorXd mean;
  Eigen::MatrixXd cov;       // Gaussian (fit_em)
  Eigen::MatrixXd loadings;  // factor analyser (fit_mfa): D x q, Σ = W Wᵀ + diag(psi)
  Eigen::VectorXd psi;
  double theta[auto_terrain::kSlipBasis] = {};
  double sigma_pct = 1;
  double pitch_lo_deg = 0, pitch_hi_deg = 0;
};

struct EmResult {
  std::vector<EmComponent> components;
  Eigen::MatrixXd resp;            // n x K final responsibilities
  double log_likelihood = 0;       // of the fitted objective (vision + slip for Slip)
  double vision_log_likelihood = 0;
  double predictive_log_likelihood = 0;  // Σ log Σ_j P(j|x) N(z; f_j(y), σ_j²) on the training set
  int iterations = 0;              // of the winning restart
  bool converged = false;
  int restarts_run = 0;
  int winner = -1;                 // index of the winning restart (labels: 0)
  int reseeded = 0;                // components re-seeded in the winning restart
  int components_dropped = 0;      // Gate::Discriminative: components that emptied and were dropped (K effective = components.size())
  std::vector<double> restart_log_likelihoods;
  std::vector<double> restart_predictive_log_likelihoods;
  std::vector<double> restart_cv_log_likelihoods;  // Select::CrossValidated: every restart's score
  // Gate::Discriminative (the winner's): the softmax gate, its objective per iteration (the
  // penalised conditional log-likelihood; log_likelihood is its final value), iterations on which
  // it fell (outside re-seeding: 0 unless something is wrong), expert updates refused because they
  // would have lowered the bound, and Newton steps taken.
  Eigen::MatrixXd gate_w;  // K x d
  Eigen::VectorXd gate_b;  // K
  std::vector<double> objective_trace;
  int objective_decreases = 0;
  int expert_updates_refused = 0;
  int gate_newton_steps = 0;
  std::vector<std::string> label_names;  // Labels: component j is true class label_classes[j]
  std::vector<int> label_classes;
  std::string error;
};

// Fits the mixture. False (and result.error) on bad input or when no restart succeeded.
bool fit_em(const EmData& data, const EmConfig& config, EmResult& result);

// Gate::Discriminative's fit (fit_em calls it after validating the input; AutoGate.cpp).
bool fit_gated(const EmData& data, const EmConfig& config, EmResult& result);
// Σ_i log Σ_j g_j(x_i) N(z_i; f_j(y_i), σ_j²) of a gate (K x d weights, K biases) and its
// experts (their curves as fitted: the pitch range is ignored); n x K responsibilities into resp
// when not null.
double gate_conditional_ll(const EmData& data, const Eigen::MatrixXd& w, const Eigen::VectorXd& b,
                           const std::vector<EmComponent>& experts, Eigen::MatrixXd* resp = nullptr);

// Chapter 4 (thesis 4.3-4.4, ALGORITHMS.md §7): a mixture of factor analysers over the full
// (standardised) feature vector, x | j ~ N(μ_j, W_j W_jᵀ + Ψ_j), with the same slip factor, anneal,
// restarts, winner rule and re-seeding as fit_em; the slip curves constrained monotone and
// ridge-regularised (config.monotone is forced on). M-step per component: weighted mean, then one
// factor-analysis EM step on the weighted scatter (Ghahramani & Hinton 1996) computed through the
// q-dimensional posterior, never forming a D x D matrix; ψ ≥ psi_floor.
bool fit_mfa(const EmData& data, const EmConfig& config, EmResult& result);

// Vision-only posterior P(j | x) and the mixture prediction Σ_j P(j|x) f(y; θ_j) with its spread
// (mixture variance: Σ P_j (σ_j² + f_j²) − mean²).
void predict(const EmResult& fit, const Eigen::VectorXd& x, double pitch_deg, double& slip_pct, double& sigma_pct,
             std::vector<double>* posterior = nullptr);

// Accuracy of the assignment after the best one-to-one matching of components to classes
// (Hungarian method on the confusion counts; unmatched components count as wrong).
double matched_accuracy(const std::vector<int>& assigned, int components, const std::vector<int>& truth,
                        int classes, std::vector<int>* match = nullptr);

// Maximum-weight assignment of rows to columns of a (rows x cols) weight matrix: col_of_row[r]
// (-1 when rows > cols and r is unmatched). Hungarian method, O(n^3).
std::vector<int> hungarian_max(const std::vector<std::vector<double>>& weight);

// Copies the fit into the flight model's components (Cholesky factors of the covariances).
bool to_flight_components(const EmResult& fit, auto_terrain::AutoTerrainModel& model, std::string* err);
// The same for a fit_mfa result into a factor-kind model (dims, latent_dims, input scaling set by
// the caller); computes the flight's derived factors (factor_prepare).
bool to_flight_factors(const EmResult& fit, auto_terrain::AutoTerrainModel& model, std::string* err);

}  // namespace slipnav::auto_learn
