#pragma once
// A scenario: everything a run needs, as a validated value (parsed from YAML by ftc_config;
// this header is middleware- and parser-free). Units: s, m, m/s, m/s^2.
//
// Defaults are the paper's example (Section 6, with docs/paper-notes.md items 2-4 and 7 applied).

#include <optional>
#include <string>
#include <vector>

#include "ftc/graph.h"
#include "ftc/power.h"
#include "ftc/signal.h"

namespace ftc {

/// The most followers a scenario may have. The design and the simulator hold N x N matrices
/// (Q, M = Q + B), and `ftc run` starts N + 2 processes: 1000 keeps both far from exhausting a
/// machine, and the check comes before anything per follower is built.
constexpr int kMaxFollowers = 1000;
/// The largest scenario file read (bytes): 1000 followers with disturbances and comments take
/// about 200 KiB, and the YAML parser needs ~100 times a file's size in memory.
constexpr unsigned long long kMaxScenarioBytes = 2ULL << 20;

/// The largest magnitudes a run of a scenario can plausibly produce: a received sample beyond
/// them is refused as corrupt or forged (a finite 1e300 is no state), whoever sent it.
struct PlausibleLimits {
  double state = 0.0;    ///< |x|, |v|, |xhat|, |vhat| (m, m/s)
  double control = 0.0;  ///< |u| (m/s^2)
  int axes = 1;          ///< entries used of a d-vector (the dimension d); the others must be exactly 0
};

enum class Protocol { kAutonomous, kNonAutonomous };
enum class Scheme { kEuler, kImplicit };

std::string ProtocolName(Protocol p);  ///< "autonomous" / "non-autonomous"
std::string SchemeName(Scheme s);      ///< "euler" / "implicit"

struct LeaderSpec {
  double x0 = -1.0;                              ///< m
  double v0 = 0.0;                               ///< m/s
  Signal input = Signal::Cosine(4.0, 2.0, 0.0);  ///< u0(t), m/s^2
  std::optional<double> u_max;                   ///< declared |u0| <= u_max; default sup|u0|
};

struct FollowerSpec {
  double x0 = 0.0;              ///< m
  double v0 = 0.0;              ///< m/s
  double xhat0 = 0.0;           ///< initial estimate of x0, m
  double vhat0 = 0.0;           ///< initial estimate of v0, m/s
  Signal disturbance;           ///< Delta_i(t), m/s^2
  std::optional<double> delta;  ///< declared |Delta_i| <= delta_i; default sup|Delta_i|
  /// Formation offset d_i, m: follower i tracks x0 + d_i (docs/formations.md). The observer
  /// still estimates the leader's (x0, v0); only the controller's error is shifted.
  double offset = 0.0;
};

struct ObserverSpec {
  PqkParams rho{1.0, 2.0, 1.5, 3.0, 0.5};  ///< alpha, beta, p, q, k
  double deadline_velocity = 0.1;          ///< T_c1 of Theorem 3, s
  double deadline_position = 0.9;          ///< T_c2, s (docs/paper-notes.md item 2)
  double zeta_x = 0.0;                     ///< >= 0 (docs/paper-notes.md item 4)
  std::optional<double> kappa_x;           ///< override; default N gamma / (lambda_min T_c2)
  std::optional<double> kappa_v;           ///< override; default N gamma / (lambda_min T_c1)
  std::optional<double> zeta_v;            ///< override; default u0max / kappa_v
};

struct ControllerSpec {
  double alpha1 = 0.25;
  double beta1 = 4.0;
  PqkParams rho2{0.25, 4.0, 1.5, 3.0, 0.5};  ///< alpha2, beta2, p', q', k'
  double that_c1 = 1.0;                      ///< s
  double that_c2 = 1.0;                      ///< s
  std::optional<double> zeta;                ///< override for every i; default u0max + delta_i
  double start = 0.0;                        ///< T'_o: the controller is active from here, s
};

/// How T_alpha and T_beta are chosen (docs/paper-notes.md, "Theorem 5, corrected"): kPaper
/// takes them as given (the paper's 0.016 and 0.055 s violate the window condition, and the
/// observer may settle after t0 + eta_1 T_c1); kCorrected requires each window to cover its
/// deadline in tau-time (TimeVaryingGain::TauCovered() >= T_c) and defaults them to the
/// smallest that do. A scenario file that names no design gets kCorrected.
enum class NonAutonomousDesign { kCorrected, kPaper };

struct NonAutonomousSpec {
  NonAutonomousDesign design = NonAutonomousDesign::kPaper;  ///< the YAML default is corrected
  double alpha_hat[3] = {220.0, 90.0, 1.8};                  ///< alpha_hat_1..3, 1/s
  double horizon[3] = {0.016, 0.055, 1.5};                   ///< T_alpha, T_beta, T_gamma
  std::optional<double> tc3;                                 ///< T_c3; default That_c1 + That_c2
  double t0 = 0.0;                                           ///< observer start t0, s
};

struct SimulationSpec {
  double dt = 1e-5;              ///< plant integration step, s
  std::optional<double> period;  ///< observer/controller period h, s (default dt)
  double duration = 3.0;         ///< horizon, s
  double tolerance = 1e-3;       ///< settling tolerance (all three errors)
  std::optional<double> tolerance_observer_velocity;
  std::optional<double> tolerance_observer_position;
  std::optional<double> tolerance_tracking;
  double sample_period = 1e-3;        ///< trajectory.csv row spacing, s (rounded to periods)
  std::optional<double> steady_from;  ///< start of the steady-state window; default 5/6 duration
  Scheme scheme = Scheme::kEuler;
};

/// The most axes an agent may have (dimension: d, docs/dimensions.md): the plane and space.
constexpr int kMaxDimension = 3;

/// The per-axis part of a scenario in R^d: everything that is a d-vector (states, estimates,
/// inputs, disturbances, their bounds and the formation offsets).
struct AxisSpec {
  LeaderSpec leader;
  std::vector<FollowerSpec> followers;
};

struct Scenario {
  std::string name = "paper-example";
  Protocol protocol = Protocol::kAutonomous;
  Graph graph;
  LeaderSpec leader;
  std::vector<FollowerSpec> followers;
  ObserverSpec observer;
  ControllerSpec controller;
  NonAutonomousSpec non_autonomous;
  SimulationSpec simulation;
  /// Axes 2..d of agents in R^d (docs/dimensions.md); axis 1 is `leader` and `followers`.
  /// Empty: the paper's scalar agents. The laws act on each axis alone (componentwise).
  std::vector<AxisSpec> extra_axes;

  [[nodiscard]] int n() const { return graph.n; }
  /// d: 1 for the paper's scalar agents.
  [[nodiscard]] int dimension() const { return 1 + static_cast<int>(extra_axes.size()); }
  [[nodiscard]] double Period() const { return simulation.period.value_or(simulation.dt); }
  /// Number of loop periods: round(duration / h).
  [[nodiscard]] long long Steps() const;
  /// Plant sub-steps per period: round(h / dt).
  [[nodiscard]] int SubSteps() const;
};

/// The paper's example with the graph of docs/paper-notes.md item 7 (edges 1-3, 1-4, 1-5, 2-5,
/// b_1 = b_2 = 1) built in code: the reference the YAML file is tested against.
Scenario PaperExample();

/// Limits from the scenario's scale: the largest initial value and the leader's reach over the
/// horizon (|x0| + |v0| T + U T^2 / 2, U = the declared or actual sup |u0|), times 1e6 for
/// states and 1e9 for controls (transients of the fixed-time laws stay far below), and never
/// above the divergence limit of the metrics (1e12).
PlausibleLimits PlausibleMagnitudes(const Scenario& s);

/// Axis a (0-based, < dimension()) of s as a scalar scenario: the paper's problem on that axis,
/// with that axis's leader and followers and everything else shared.
Scenario AxisScenario(const Scenario& s, int a);

/// The formation offsets d_i (index i-1), or empty when every one is 0 (no formation).
std::vector<double> FormationOffsets(const Scenario& s);

/// Range checks on a parsed scenario; each error names the field ("observer.rho.k: ...").
/// The longest scenario name (it is part of an output directory's name).
inline constexpr std::size_t kMaxNameLength = 100;
/// Why `name` is not a plain file name (empty when it is): 1..kMaxNameLength characters of
/// letters, digits, '.', '_' and '-', not starting with '.'.
std::string FileNameProblem(const std::string& name);
std::vector<std::string> ValidateScenario(const Scenario& s);

}  // namespace ftc
