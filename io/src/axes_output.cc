#include "ftc/axes_output.h"

namespace ftc {

std::string AxesTrajectoryHeader(int n, int d) {
  std::string h = "t";
  const auto axes = [&](const std::string& name) {
    for (int a = 1; a <= d; ++a) h += "," + name + "_" + std::to_string(a);
  };
  axes("x0");
  axes("v0");
  for (const char* g : {"x", "v", "xhat", "vhat", "u"})
    for (int i = 1; i <= n; ++i) axes(g + std::to_string(i));
  return h + "\n";
}

AxesTrajectoryWriter::AxesTrajectoryWriter(const std::string& path, const Scenario& s)
    : file_(path), n_(s.n()), sample_every_(SampleEvery(s)), final_k_(s.Steps()) {
  for (int a = 0; a < s.dimension(); ++a) metrics_.push_back(MakeRunMetrics(AxisScenario(s, a)));
  file_.Put(AxesTrajectoryHeader(n_, s.dimension()));
}

void AxesTrajectoryWriter::OnStep(const std::vector<StepRecord>& axes) {
  for (std::size_t a = 0; a < axes.size(); ++a) metrics_[a].Add(axes[a]);
  const StepRecord& r0 = axes.front();
  if (r0.k % sample_every_ != 0 && r0.k != final_k_) return;
  line_.clear();
  char buf[32];
  const auto put = [&](double v, bool comma) {
    const int len = std::snprintf(buf, sizeof buf, "%.17g", v);
    if (comma) line_.push_back(',');
    line_.append(buf, static_cast<std::size_t>(len));
  };
  put(r0.t, false);
  for (const StepRecord& r : axes) put(r.x0, true);
  for (const StepRecord& r : axes) put(r.v0, true);
  for (int g = 0; g < 5; ++g) {
    for (int i = 0; i < n_; ++i) {
      for (const StepRecord& r : axes) {
        const double* col[5] = {r.x, r.v, r.xhat, r.vhat, r.u};
        if (r.Present(i))
          put(col[g][i], true);
        else
          line_ += ",nan";  // a lost follower: no data (as TrajectoryWriter)
      }
    }
  }
  line_.push_back('\n');
  file_.Put(line_);  // flushed: a crash keeps every row already written
  ++rows_;
}

RunMetrics AxesTrajectoryWriter::Merged() const {
  RunMetrics m = metrics_.front();
  for (std::size_t a = 1; a < metrics_.size(); ++a) m.Merge(metrics_[a]);
  return m;
}

nlohmann::json BuildAxesSummary(const Scenario& s, const std::vector<Design>& designs, const AxesTrajectoryWriter& w,
                                const RunStatus& st) {
  using nlohmann::json;
  const int d = s.dimension();
  json j = BuildSummary(AxisScenario(s, 0), designs.front(), w.Merged(), st);
  j["dimension"] = d;
  json axes = json::array();
  for (int a = 0; a < d; ++a) {
    const json one = BuildSummary(AxisScenario(s, a), designs[static_cast<std::size_t>(a)],
                                  w.axis_metrics()[static_cast<std::size_t>(a)], st);
    axes.push_back({{"axis", a + 1},
                    {"settling_time", one["settling_time"]},
                    {"steady_state", one["steady_state"]},
                    {"bounds_met", one["bounds_met"]},
                    {"gains", one["gains"]}});
  }
  j["axes"] = axes;
  json offsets = nullptr;  // per follower, a d-vector; null without a formation on any axis
  std::vector<std::vector<double>> per_axis;
  bool any = false;
  for (int a = 0; a < d; ++a) {
    per_axis.push_back(FormationOffsets(AxisScenario(s, a)));
    per_axis.back().resize(static_cast<std::size_t>(s.n()), 0.0);  // empty: every d_i = 0
    any = any || !FormationOffsets(AxisScenario(s, a)).empty();
  }
  if (any) {
    offsets = json::array();
    for (std::size_t i = 0; i < static_cast<std::size_t>(s.n()); ++i) {
      json v = json::array();
      for (const std::vector<double>& axis : per_axis) v.push_back(axis[i]);
      offsets.push_back(v);
    }
  }
  j["formation_offsets"] = offsets;
  return j;
}

}  // namespace ftc
