#pragma once
// Consensus metrics, measured on every period (not only on recorded samples).
//
//   observer velocity error  max_i |vh_i - v0|
//   observer position error  max_i |xh_i - x0|
//   tracking error           max_i max(|x_i - x0|, |v_i - v0|)
//
// Settling time at tolerance tol: the first period after the last one whose error exceeds
// tol, i.e. (k_last + 1) h; 0 if it never exceeds; "not settled" if it still exceeds at the
// end of the run. Slack = bound - settling time (paper's Table 1).

#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace ftc {

/// One period of the whole system: views into the driver's arrays (index i-1).
struct StepRecord {
  long long k = 0;
  double t = 0.0;
  double x0 = 0.0;
  double v0 = 0.0;
  double u0 = 0.0;
  int n = 0;
  const double* x = nullptr;
  const double* v = nullptr;
  const double* xhat = nullptr;
  const double* vhat = nullptr;
  const double* u = nullptr;
  /// Whether follower i+1 has data this period; null: every one. A follower the run went on
  /// without (ftc run --on-agent-loss continue) has none after its last recorded period.
  const bool* present = nullptr;
  [[nodiscard]] bool Present(int i) const { return present == nullptr || present[i]; }
};

struct StepErrors {
  double observer_velocity = 0.0;
  double observer_position = 0.0;
  double tracking = 0.0;
  double position = 0.0;  ///< max_i |x_i - d_i - x0| (d_i the formation offset, 0 by default)
  double velocity = 0.0;  ///< max_i |v_i - v0|
};

/// The errors over the followers present and judged (`judged`, index i-1; empty: all).
/// `offsets` (index i-1; empty: all 0) are the formation offsets d_i: follower i's position
/// error is x_i - d_i - x0, computed in that order (x_i - 0 = x_i exactly).
StepErrors ComputeErrors(const StepRecord& r, const std::vector<bool>& judged = {},
                         const std::vector<double>& offsets = {});

/// Non-finite or exploding (|value| > kDivergenceLimit) state or input, named with the agent
/// and the time; empty when the record is sane.
constexpr double kDivergenceLimit = 1e12;
std::optional<std::string> FindDivergence(const StepRecord& r);

class SettlingMeter {
 public:
  explicit SettlingMeter(double tolerance = 0.0) : tolerance_(tolerance) {}
  void Add(long long k, double error) {
    if (!(error <= tolerance_)) last_exceed_ = k;  // NaN counts as exceeding
    last_k_ = k;
  }
  [[nodiscard]] double tolerance() const { return tolerance_; }
  /// Judges two errors of the same periods together: the error max(e, e') exceeds the
  /// tolerance wherever either does (axes of agents in R^d, the infinity norm over axes).
  void Merge(const SettlingMeter& o) {
    last_exceed_ = std::max(last_exceed_, o.last_exceed_);
    last_k_ = std::max(last_k_, o.last_k_);
  }
  /// Settling time for period h; empty if the error still exceeds at the last period.
  [[nodiscard]] std::optional<double> Time(double h) const {
    if (last_k_ < 0 || last_exceed_ == last_k_) return std::nullopt;
    return static_cast<double>(last_exceed_ + 1) * h;
  }

 private:
  double tolerance_;
  long long last_exceed_ = -1;
  long long last_k_ = -1;
};

struct SteadyState {
  double position = 0.0;           ///< max |x_i - x0| over t >= from
  double velocity = 0.0;           ///< max |v_i - v0|
  double position_estimate = 0.0;  ///< max |xh_i - x0|
  double velocity_estimate = 0.0;  ///< max |vh_i - v0|
  long long samples = 0;
};

/// Everything measured over a run. A small value type fed one record per period.
class RunMetrics {
 public:
  RunMetrics(double tol_velocity, double tol_position, double tol_tracking, double steady_from)
      : velocity_(tol_velocity), position_(tol_position), tracking_(tol_tracking), steady_from_(steady_from) {}
  void Add(const StepRecord& r);
  /// Judges only these followers (1..N), over the whole run: the others were lost during it.
  void JudgeOnly(const std::vector<int>& followers, int n);
  /// Judges another axis of the same run together with this one (agents in R^d): every error
  /// becomes the largest over the axes, so each settling time is the latest over the axes and
  /// the steady state the largest.
  void Merge(const RunMetrics& o);
  /// The formation offsets d_i (index i-1): tracking is judged on x_i - d_i - x0.
  void Offsets(std::vector<double> d) { offsets_ = std::move(d); }
  [[nodiscard]] const SettlingMeter& observer_velocity() const { return velocity_; }
  [[nodiscard]] const SettlingMeter& observer_position() const { return position_; }
  [[nodiscard]] const SettlingMeter& tracking() const { return tracking_; }
  [[nodiscard]] const SteadyState& steady() const { return steady_; }
  [[nodiscard]] double steady_from() const { return steady_from_; }
  [[nodiscard]] long long periods() const { return periods_; }

 private:
  SettlingMeter velocity_;
  SettlingMeter position_;
  SettlingMeter tracking_;
  double steady_from_;
  SteadyState steady_;
  long long periods_ = 0;
  std::vector<bool> judged_;     ///< index i-1; empty: every follower
  std::vector<double> offsets_;  ///< index i-1; empty: every d_i = 0
};

}  // namespace ftc
