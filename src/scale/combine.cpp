// Combining per-class evidence into one scale. Heights of one class in one room are not
// independent draws (a room has one kind of chair), so a class's mean carries at most the
// information of rho^-1 objects: v_k = r_k^2 (rho + (1 - rho) / n_k) + meas^2 / n_k.
#include <cmath>

#include "metricsfm/error.hpp"
#include "metricsfm/scale.hpp"

namespace metricsfm {

CombinedScale CombineClassGroups(const std::vector<ClassGroup>& groups, double rho) {
  if (!(rho >= 0 && rho <= 1)) throw Error(ErrorKind::kInternal, "class correlation must lie in 0..1");
  CombinedScale out;
  out.group_weight.assign(groups.size(), 0.0);
  double sum_w = 0, sum_wu = 0;
  std::vector<double> info(groups.size(), 0.0), ubar(groups.size(), 0.0);
  out.group_scale.assign(groups.size(), 0.0);
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const ClassGroup& g = groups[k];
    double n = 0, su = 0, smeas = 0, sw2 = 0;
    for (std::size_t i = 0; i < g.heights.size(); ++i) {
      const double w = g.weights.empty() ? 1.0 : g.weights[i];
      if (!(w > 0) || !(g.heights[i] > 0)) continue;
      const double m = g.meas_rel_sd.empty() ? 0.0 : g.meas_rel_sd[i];
      n += w;
      sw2 += w * w;
      su += w * (std::log(g.prior_mean) - std::log(g.heights[i]));
      smeas += w * m * m;
    }
    if (n <= 0) continue;
    // Weighted mean; its effective count is Kish's (sum w)^2 / sum w^2.
    const double n_eff = n * n / sw2;
    const double r = g.prior_sd / g.prior_mean;
    const double v = r * r * (rho + (1 - rho) / n_eff) + (smeas / n) / n_eff;
    info[k] = 1.0 / v;
    sum_w += info[k];
    ubar[k] = su / n;  // weighted mean log ratio
    out.group_scale[k] = std::exp(ubar[k]);
    sum_wu += info[k] * ubar[k];
    ++out.dof;
  }
  if (sum_w <= 0) throw Error(ErrorKind::kScaleUndetermined, "no furniture evidence to combine");
  const double u = sum_wu / sum_w;
  out.scale = std::exp(u);
  out.rel_sigma = std::sqrt(1.0 / sum_w);
  for (std::size_t k = 0; k < groups.size(); ++k) {
    out.group_weight[k] = info[k] / sum_w;
    out.chi2 += info[k] * (ubar[k] - u) * (ubar[k] - u);
  }
  out.dof -= 1;
  return out;
}

}  // namespace metricsfm
