// The mapping step's last pass: models that share registered images with the largest are joined
// to it (sfm/model_join: the shared camera's two poses and the depths of the points both models
// triangulated from it), their tracks triangulated again from the matches with every pose fixed
// (`colmap point_triangulator`), then one bundle adjustment of the whole (`colmap bundle_adjuster`;
// their logs WS/log/join_triangulation.log and join_adjustment.log).
// A join is kept only when the adjusted model still reprojects as well as a mapping does.
#include <algorithm>

#include "metricsfm/error.hpp"
#include "metricsfm/sfm/model_join.hpp"
#include "sparse_steps.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

// A joined model whose mean reprojection error is above this many pixels, or this many times the
// larger model's, has a wrong join in it (a mapping stays well under a pixel on sharp images).
constexpr double kMaxJoinedErrorPx = 2.0;
constexpr double kMaxJoinedErrorRatio = 2.0;
// Each join triangulates and adjusts the whole model again: a mapping that left many small models
// sharing cameras with the largest tries the largest of them only.
constexpr std::size_t kMaxJoinTries = 8;

// The merged poses triangulated and adjusted by COLMAP in scratch folders of WS/sparse.tmp;
// nullopt when COLMAP gives up on them.
std::optional<Reconstruction> TriangulateAndAdjust(SparseRun& run, const fs::path& images_dir,
                                                   const Reconstruction& merged) {
  const fs::path scratch = run.ws.sparse_tmp() / "join";
  const fs::path in = scratch / "poses", triangulated = scratch / "triangulated", adjusted = scratch / "adjusted";
  fs::remove_all(scratch);
  for (const fs::path& d : {in, triangulated, adjusted}) fs::create_directories(d);
  WriteModel(merged, in, ModelFormat::kBinary);
  const std::string refine = run.opt.fix_intrinsics ? "0" : "1";
  try {
    run.colmap.Run("join_triangulation", "point_triangulator",
                   {"--database_path", run.ws.database().string(), "--image_path", images_dir.string(), "--input_path",
                    in.string(), "--output_path", triangulated.string(), "--Mapper.num_threads",
                    std::to_string(run.threads)},
                   run.run_opts);
    run.colmap.Run("join_adjustment", "bundle_adjuster",
                   {"--input_path", triangulated.string(), "--output_path", adjusted.string(),
                    "--BundleAdjustment.refine_focal_length", refine, "--BundleAdjustment.refine_principal_point", "0",
                    "--BundleAdjustment.refine_extra_params", refine},
                   run.run_opts);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::kExternalTool) throw;
    fs::remove_all(scratch);
    return std::nullopt;
  }
  std::optional<Reconstruction> out;
  if (HasModel(adjusted)) out = ReadModel(adjusted);
  fs::remove_all(scratch);
  return out;
}

// The models WS/sparse holds besides the largest (sparse/0), largest first as AdoptModels numbered them.
std::vector<Reconstruction> OtherModels(const Workspace& ws) {
  std::vector<Reconstruction> others;
  for (int i = 1; HasModel(ws.sparse() / std::to_string(i)); ++i) others.push_back(ReadModel(ws.sparse() / std::to_string(i)));
  return others;
}

// One join of `model` with one of `others` that holds images it lacks, kept when it reprojects well.
bool JoinOne(SparseRun& run, const fs::path& images_dir, Reconstruction& model, std::vector<Reconstruction>& others,
             JoinFigures& fig) {
  for (auto it = others.begin(); it != others.end() && fig.tried < kMaxJoinTries; ++it) {
    const bool adds = std::any_of(it->images.begin(), it->images.end(),
                                  [&](const auto& im) { return !model.images.count(im.first); });
    if (!adds) continue;
    const std::optional<ModelJoin> join = JoinThroughSharedImages(model, *it);
    if (!join) continue;
    ++fig.tried;
    std::optional<Reconstruction> joined = TriangulateAndAdjust(run, images_dir, MergedPoses(model, *it, join->other_to_ref));
    if (!joined || joined->images.size() <= model.images.size()) continue;
    const double limit = std::min(kMaxJoinedErrorPx, kMaxJoinedErrorRatio * std::max(model.MeanReprojectionError(),
                                                                                       it->MeanReprojectionError()));
    if (!(joined->MeanReprojectionError() <= limit)) continue;
    fig.joined_images += joined->images.size() - model.images.size();
    ++fig.joined;
    model = std::move(*joined);
    others.erase(it);
    return true;
  }
  return false;
}

}  // namespace

JoinFigures JoinModelsThroughSharedImages(SparseRun& run, const fs::path& images_dir, std::size_t& count,
                                          Reconstruction& model) {
  JoinFigures fig;
  if (!run.opt.join_models || count < 2) return fig;
  std::vector<Reconstruction> others = OtherModels(run.ws);
  while (JoinOne(run, images_dir, model, others, fig)) {
  }
  if (fig.joined == 0) return fig;
  // The joined model and the rest through the same adoption as a mapping's (largest first).
  const fs::path tmp = run.ws.sparse_tmp();
  fs::remove_all(tmp);
  fs::create_directories(tmp);
  WriteModel(model, tmp / "0", ModelFormat::kBinary);
  for (std::size_t i = 0; i < others.size(); ++i) WriteModel(others[i], tmp / std::to_string(i + 1), ModelFormat::kBinary);
  auto adopted = AdoptModels(run.ws);
  count = adopted.first;
  model = std::move(adopted.second);
  return fig;
}

}  // namespace metricsfm
