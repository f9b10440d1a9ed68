// Bags of words, their similarities, and the pair lists drawn from them.
#include "metricsfm/sfm/retrieval.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>

#include "metricsfm/error.hpp"

namespace metricsfm {
namespace {

std::pair<std::uint32_t, std::uint32_t> Ordered(std::uint32_t a, std::uint32_t b) { return {std::min(a, b), std::max(a, b)}; }

}  // namespace

WordBag CountWords(const std::vector<int>& words) {
  std::map<int, int> counts;
  for (int w : words)
    if (w >= 0) ++counts[w];
  WordBag bag;
  bag.reserve(counts.size());
  // Square-rooted counts: a wall paper repeating one pattern a hundred times is not a hundred
  // times the evidence of one distinctive corner.
  for (const auto& [w, c] : counts) bag.emplace_back(w, std::sqrt(static_cast<float>(c)));
  return bag;
}

void SetInverseFrequencies(Vocabulary& v, std::vector<WordBag>& bags) {
  const std::size_t k = static_cast<std::size_t>(v.words.rows());
  std::vector<std::size_t> holding(k, 0);
  for (const auto& bag : bags)
    for (const auto& [w, weight] : bag) ++holding.at(static_cast<std::size_t>(w));
  v.idf.assign(k, 0.f);
  const double images = static_cast<double>(bags.size());
  for (std::size_t w = 0; w < k; ++w)
    if (holding[w] > 0) v.idf[w] = static_cast<float>(std::log(images / static_cast<double>(holding[w])));
  for (auto& bag : bags) {
    double norm2 = 0;
    for (auto& [w, weight] : bag) {
      weight *= v.idf[static_cast<std::size_t>(w)];
      norm2 += static_cast<double>(weight) * weight;
    }
    if (norm2 > 0)
      for (auto& entry : bag) entry.second = static_cast<float>(entry.second / std::sqrt(norm2));
  }
}

Eigen::MatrixXf BagSimilarities(const std::vector<WordBag>& bags, int words) {
  const auto n = static_cast<Eigen::Index>(bags.size());
  Eigen::MatrixXf dense = Eigen::MatrixXf::Zero(words, n);  // one column per image
  for (Eigen::Index i = 0; i < n; ++i)
    for (const auto& [w, weight] : bags[static_cast<std::size_t>(i)]) dense(w, i) = weight;
  Eigen::MatrixXf s = dense.transpose() * dense;
  s.diagonal().setZero();
  return s;
}

ImagePairs MostSimilarPairs(const Eigen::MatrixXf& sim, const std::vector<std::uint32_t>& ids, int k) {
  const std::size_t n = ids.size();
  if (static_cast<std::size_t>(sim.rows()) != n || static_cast<std::size_t>(sim.cols()) != n)
    throw Error(ErrorKind::kInternal, "similarity matrix does not match the image list");
  ImagePairs pairs;
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::iota(order.begin(), order.end(), 0);
    const std::size_t take = std::min<std::size_t>(static_cast<std::size_t>(std::max(0, k)), n - 1);
    auto more_similar = [&](std::size_t a, std::size_t b) {
      const float sa = sim(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(a));
      const float sb = sim(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(b));
      return sa != sb ? sa > sb : a < b;
    };
    order.erase(order.begin() + static_cast<std::ptrdiff_t>(i));
    std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(take), order.end(), more_similar);
    for (std::size_t r = 0; r < take; ++r)
      if (sim(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(order[r])) > 0) pairs.push_back(Ordered(ids[i], ids[order[r]]));
    order.resize(n);
  }
  return UnionOfPairs({pairs});
}

ImagePairs LoopPairs(const Eigen::MatrixXf& sim, const std::vector<std::uint32_t>& order, int k, int window) {
  // The window's similarities set to 0, so that the nearest-k rule only reaches beyond it.
  Eigen::MatrixXf far = sim;
  const auto n = static_cast<Eigen::Index>(order.size());
  if (far.rows() != n || far.cols() != n) throw Error(ErrorKind::kInternal, "similarity matrix does not match the image order");
  const auto w = static_cast<Eigen::Index>(std::max(0, window));
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = std::max<Eigen::Index>(0, i - w); j <= std::min(n - 1, i + w); ++j) far(i, j) = 0.f;
  return MostSimilarPairs(far, order, k);
}

std::optional<ImagePairs> UnregisteredPairs(const std::vector<std::uint32_t>& ids, const std::set<std::uint32_t>& registered,
                                            const ImagePairs& matched, std::size_t max_pairs) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
  for (const auto& [a, b] : matched) seen.insert(std::minmax(a, b));
  ImagePairs out;
  for (std::uint32_t outside : ids) {
    if (registered.count(outside)) continue;
    for (std::uint32_t other : ids) {
      if (other == outside || !seen.insert(std::minmax(outside, other)).second) continue;
      if (out.size() == max_pairs) return std::nullopt;
      out.push_back(std::minmax(outside, other));
    }
  }
  return out;
}

std::vector<int> ConnectedPieces(const std::vector<std::uint32_t>& ids, const ImagePairs& verified) {
  std::map<std::uint32_t, std::size_t> index;
  for (std::size_t i = 0; i < ids.size(); ++i) index[ids[i]] = i;
  std::vector<std::size_t> parent(ids.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& [a, b] : verified) {
    const auto ia = index.find(a), ib = index.find(b);
    if (ia == index.end() || ib == index.end()) continue;
    parent[root(ia->second)] = root(ib->second);
  }
  // Pieces numbered in order of their first image.
  std::map<std::size_t, int> number;
  std::vector<int> piece(ids.size());
  for (std::size_t i = 0; i < ids.size(); ++i) {
    const auto it = number.emplace(root(i), static_cast<int>(number.size())).first;
    piece[i] = it->second;
  }
  return piece;
}

ImagePairs BridgePairs(const Eigen::MatrixXf& sim, const std::vector<std::uint32_t>& ids, const std::vector<int>& piece,
                       const ImagePairs& tried, int per_piece) {
  const std::set<std::pair<std::uint32_t, std::uint32_t>> done(tried.begin(), tried.end());
  const int pieces = piece.empty() ? 0 : *std::max_element(piece.begin(), piece.end()) + 1;
  if (pieces < 2) return {};
  std::vector<ImagePairs> lists;
  for (int p = 0; p < pieces; ++p) {
    std::vector<std::pair<float, std::pair<std::uint32_t, std::uint32_t>>> candidates;
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (piece[i] != p) continue;
      for (std::size_t j = 0; j < ids.size(); ++j) {
        if (piece[j] == p) continue;
        const auto pair = Ordered(ids[i], ids[j]);
        const float s = sim(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
        if (s > 0 && !done.count(pair)) candidates.push_back({s, pair});
      }
    }
    const std::size_t take = std::min(candidates.size(), static_cast<std::size_t>(std::max(0, per_piece)));
    std::partial_sort(candidates.begin(), candidates.begin() + static_cast<std::ptrdiff_t>(take), candidates.end(),
                      [](const auto& a, const auto& b) { return a.first != b.first ? a.first > b.first : a.second < b.second; });
    ImagePairs list;
    for (std::size_t r = 0; r < take; ++r) list.push_back(candidates[r].second);
    lists.push_back(std::move(list));
  }
  return UnionOfPairs(lists);
}

ImagePairs UnionOfPairs(const std::vector<ImagePairs>& lists) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
  ImagePairs out;
  for (const auto& list : lists)
    for (const auto& [a, b] : list) {
      if (a == b) continue;
      const auto pair = Ordered(a, b);
      if (seen.insert(pair).second) out.push_back(pair);
    }
  return out;
}

void RetrievalOptions::Check() const {
  CheckRange("--retrieval-neighbours", neighbours, 1, 1000);
  CheckRange("RetrievalOptions.capture_neighbours", capture_neighbours, 0, 1000);
  CheckRange("RetrievalOptions.branching", branching, 2, 4096);
  CheckRange("RetrievalOptions.training_descriptors", training_descriptors, 1000, 100000000);
  CheckRange("RetrievalOptions.kmeans_iterations", kmeans_iterations, 1, 1000);
  CheckRange("RetrievalOptions.max_features", max_features, 16, 1 << 20);
  CheckRange("RetrievalOptions.bridge_pairs", bridge_pairs, 0, 100000);
  CheckRange("RetrievalOptions.bridge_rounds", bridge_rounds, 0, 100);
  CheckRange("--loop-neighbours", loop_neighbours, 0, 1000);
  CheckThreads("--threads", threads);
}

OptionList RetrievalOptions::ToList() const {
  OptionList l;
  l.Add("neighbours", neighbours).Add("capture_neighbours", capture_neighbours).Add("branching", branching).Add("training_descriptors", training_descriptors);
  l.Add("kmeans_iterations", kmeans_iterations).Add("max_features", max_features);
  l.Add("bridge_pairs", bridge_pairs).Add("bridge_rounds", bridge_rounds);
  return l;
}

}  // namespace metricsfm
