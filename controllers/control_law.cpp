#include "controllers/control_law.hpp"

#include "controllers/sas.hpp"

namespace wtsim::controllers {

TrimPoint TrimSchedule::at(double V) const {
  if (points.size() == 1 || V <= points.front().wind_mps) return points.front();
  if (V >= points.back().wind_mps) return points.back();
  std::size_t i = 1;
  while (points[i].wind_mps < V) ++i;
  const TrimPoint &a = points[i - 1], &b = points[i];
  const double w = (V - a.wind_mps) / (b.wind_mps - a.wind_mps);
  TrimPoint p;
  p.wind_mps = V;
  p.surface_trim = a.surface_trim + w * (b.surface_trim - a.surface_trim);
  p.theta_trim = a.theta_trim + w * (b.theta_trim - a.theta_trim);
  return p;
}

const std::vector<LawType>& law_types() {
  // One line per law; its reader lives in the law's own file.
  static const std::vector<LawType> types = {
      {"sas", read_sas},
  };
  return types;
}

}  // namespace wtsim::controllers
