// The visual vocabulary: a two-level k-means tree in RootSIFT space (a vocabulary tree of depth
// two). Sixteen thousand words keep each word rarer than once an image, which a flat vocabulary
// of that size would make slow to assign; here a descriptor meets 2 x 128 centres, not 16384.
#include <algorithm>
#include <numeric>
#include <random>

#include "metricsfm/error.hpp"
#include "metricsfm/sfm/descriptor_dots.hpp"
#include "metricsfm/sfm/retrieval.hpp"
#include "metricsfm/threads.hpp"

namespace metricsfm {

std::vector<int> NearestCentres(const DescriptorRows& centres, const DescriptorRows& rows, int threads) {
  std::vector<int> out(static_cast<std::size_t>(rows.rows()), -1);
  if (centres.rows() == 0) return out;
  // Nearest centre c of x maximises x.c - |c|^2 / 2.
  const Eigen::VectorXf half_norm = 0.5f * centres.rowwise().squaredNorm();
  constexpr std::size_t kBlock = 1024;
  const std::size_t blocks = (out.size() + kBlock - 1) / kBlock;
  ParallelFor(blocks, threads, [&](std::size_t b0, std::size_t b1, int) {
    const auto k = static_cast<std::size_t>(centres.rows());
    std::vector<float> dots;
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t r0 = b * kBlock, n = std::min(kBlock, out.size() - r0);
      dots.resize(n * k);
      DescriptorDots(rows.row(static_cast<Eigen::Index>(r0)).data(), n, centres.data(), k, dots.data());
      for (std::size_t i = 0; i < n; ++i) {
        const float* d = dots.data() + i * k;
        std::size_t best = 0;
        float best_score = d[0] - half_norm[0];
        for (std::size_t c = 1; c < k; ++c) {
          const float score = d[c] - half_norm[static_cast<Eigen::Index>(c)];
          if (score > best_score) best_score = score, best = c;
        }
        out[r0 + i] = static_cast<int>(best);
      }
    }
  }, 1);
  return out;
}

std::vector<int> AssignWords(const Vocabulary& v, const DescriptorRows& rows, int threads) {
  std::vector<int> out = NearestCentres(v.coarse, rows, threads);
  const Eigen::VectorXf half_norm = 0.5f * v.words.rowwise().squaredNorm();
  ParallelFor(out.size(), threads, [&](std::size_t i0, std::size_t i1, int) {
    for (std::size_t i = i0; i < i1; ++i) {
      if (out[i] < 0) continue;
      const int first = v.first_word[static_cast<std::size_t>(out[i])];
      const int count = v.first_word[static_cast<std::size_t>(out[i]) + 1] - first;
      const Eigen::VectorXf scores = v.words.middleRows(first, count) * rows.row(static_cast<Eigen::Index>(i)).transpose() -
                                     half_norm.segment(first, count);
      Eigen::Index best = 0;
      scores.maxCoeff(&best);
      out[i] = first + static_cast<int>(best);
    }
  }, 256);
  return out;
}

namespace {

// Lloyd's k-means from k distinct sample rows; an emptied centre restarts at a random row.
DescriptorRows KMeans(const DescriptorRows& sample, std::size_t k, int iterations, std::mt19937& rng, int threads) {
  const auto n = static_cast<std::size_t>(sample.rows());
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t i = 0; i < k; ++i) std::swap(order[i], order[i + rng() % (n - i)]);
  DescriptorRows centres(static_cast<Eigen::Index>(k), 128);
  for (std::size_t i = 0; i < k; ++i) centres.row(static_cast<Eigen::Index>(i)) = sample.row(static_cast<Eigen::Index>(order[i]));
  std::vector<int> assigned;
  for (int iter = 0; iter < iterations; ++iter) {
    std::vector<int> next = NearestCentres(centres, sample, threads);
    if (next == assigned) break;
    assigned = std::move(next);
    DescriptorRows sums = DescriptorRows::Zero(static_cast<Eigen::Index>(k), 128);
    std::vector<std::size_t> counts(k, 0);
    for (std::size_t i = 0; i < n; ++i) {
      sums.row(assigned[i]) += sample.row(static_cast<Eigen::Index>(i));
      ++counts[static_cast<std::size_t>(assigned[i])];
    }
    for (std::size_t c = 0; c < k; ++c) {
      const auto row = static_cast<Eigen::Index>(c);
      if (counts[c] > 0) centres.row(row) = sums.row(row) / static_cast<float>(counts[c]);
      else centres.row(row) = sample.row(static_cast<Eigen::Index>(rng() % n));
    }
  }
  return centres;
}

constexpr std::size_t kPerWord = 8;  // fewest descriptors a centre is fitted to

}  // namespace

Vocabulary TrainVocabulary(const DescriptorRows& sample, const RetrievalOptions& opt, std::uint32_t seed) {
  Vocabulary v;
  const auto n = static_cast<std::size_t>(sample.rows());
  v.trained_on = n;
  const auto branching = static_cast<std::size_t>(opt.branching);
  const std::size_t k = std::min(branching, n / kPerWord);
  if (k < 2) throw Error(ErrorKind::kBadInput, "too few features to build a vocabulary (" + std::to_string(n) + ")");
  std::mt19937 rng(seed);
  v.coarse = KMeans(sample, k, opt.kmeans_iterations, rng, opt.threads);
  const std::vector<int> parent = NearestCentres(v.coarse, sample, opt.threads);
  std::vector<std::vector<Eigen::Index>> members(k);
  for (std::size_t i = 0; i < n; ++i) members[static_cast<std::size_t>(parent[i])].push_back(static_cast<Eigen::Index>(i));
  std::vector<DescriptorRows> children(k);
  Eigen::Index words = 0;
  for (std::size_t c = 0; c < k; ++c) {
    const std::size_t m = members[c].size(), kc = std::min(branching, m / kPerWord);
    if (kc < 2) {  // too few to split: the coarse centre is the word
      children[c] = v.coarse.row(static_cast<Eigen::Index>(c));
    } else {
      DescriptorRows part(static_cast<Eigen::Index>(m), 128);
      for (std::size_t r = 0; r < m; ++r) part.row(static_cast<Eigen::Index>(r)) = sample.row(members[c][r]);
      children[c] = KMeans(part, kc, opt.kmeans_iterations, rng, opt.threads);
    }
    words += children[c].rows();
  }
  v.words.resize(words, 128);
  v.first_word.assign(1, 0);
  for (const auto& ch : children) {
    v.words.middleRows(v.first_word.back(), ch.rows()) = ch;
    v.first_word.push_back(v.first_word.back() + static_cast<int>(ch.rows()));
  }
  v.idf.assign(static_cast<std::size_t>(words), 1.f);
  return v;
}

}  // namespace metricsfm
