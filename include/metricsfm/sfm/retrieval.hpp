// Image retrieval for pair selection: a visual vocabulary (a two-level k-means tree over the
// collection's own RootSIFT descriptors), one bag of words per image (tf-idf, square-rooted counts against bursts of
// one repeated texture), and cosine similarity between bags. Each image is then matched with its
// k most similar images instead of all of them, so the pairs grow as n k, not n^2 / 2; pairs
// between the pieces that verification leaves apart are proposed from the same similarities.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "metricsfm/io/database.hpp"
#include "metricsfm/options.hpp"
#include "metricsfm/sfm/descriptor_dots.hpp"

namespace metricsfm {

using ImagePairs = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

struct RetrievalOptions {
  int neighbours = 20;               // each image matched with its k most similar (--retrieval-neighbours)
  int capture_neighbours = 3;        // photos in EXIF time order: each with the next few as well
  // Words = branching^2 at most: a word must be rarer than one per image for a bag to tell images
  // apart (with 8192 features an image, a thousand words all occur in every image).
  int branching = 128;
  int training_descriptors = 200000; // k-means sample, drawn evenly over the images
  int kmeans_iterations = 10;
  int max_features = 4096;           // per image when building its bag (an even subsample beyond)
  int bridge_pairs = 10;             // per separate piece and round, the most similar pairs out of it
  int bridge_rounds = 3;
  // Loop closure for sequential pairing (a video, or photos in capture order): each image with its
  // k most similar images outside its sequential window (--loop-neighbours; 0: sequential pairs only).
  int loop_neighbours = 5;
  int threads = 0;

  void Check() const;         // kUsage naming the flag
  OptionList ToList() const;  // what changes the pairs (not threads)
};

struct Vocabulary {
  DescriptorRows coarse;           // first-level centres in RootSIFT space
  DescriptorRows words;            // leaf centres, grouped by coarse centre
  std::vector<int> first_word;     // words of coarse centre c: [first_word[c], first_word[c + 1])
  std::vector<float> idf;          // log(images / images holding the word), one per word
  std::uint64_t trained_on = 0;    // descriptors in the k-means sample
};

// Index of the nearest of `centres` for each row.
std::vector<int> NearestCentres(const DescriptorRows& centres, const DescriptorRows& rows, int threads);
// Word of each row: the nearest coarse centre, then the nearest of its words.
std::vector<int> AssignWords(const Vocabulary& vocabulary, const DescriptorRows& rows, int threads);

// The tree by k-means over `sample`, deterministic for one seed: `branching` coarse centres, each
// with up to `branching` words, fewer where its descriptors number under 8 a word (kBadInput when
// the sample holds under 16). Its idf is set by SetInverseFrequencies.
Vocabulary TrainVocabulary(const DescriptorRows& sample, const RetrievalOptions& options, std::uint32_t seed = 1);

// Bag of words of one image: (word, weight) sorted by word, weights sqrt(count) before idf.
using WordBag = std::vector<std::pair<int, float>>;
WordBag CountWords(const std::vector<int>& words);
// Inverse document frequencies from every image's bag, then each bag weighted by them and made
// unit length (cosine similarity = dot product).
void SetInverseFrequencies(Vocabulary& vocabulary, std::vector<WordBag>& bags);
// images x images cosine similarities of weighted bags (diagonal 0).
Eigen::MatrixXf BagSimilarities(const std::vector<WordBag>& bags, int words);

// Each image with its k most similar others (similarity > 0), as (smaller, larger) id pairs,
// without repeats, in a deterministic order. ids[i] names row i of `similarity`.
ImagePairs MostSimilarPairs(const Eigen::MatrixXf& similarity, const std::vector<std::uint32_t>& ids, int k);

// Loop closure: each image with its k most similar others (similarity > 0) among those more than
// `window` places from it in `order` (row i of `similarity` is order[i]'s image), where sequential
// pairs never reach; (smaller, larger) id pairs without repeats.
ImagePairs LoopPairs(const Eigen::MatrixXf& similarity, const std::vector<std::uint32_t>& order, int k, int window);

// Pairs for a second verification pass after mapping: each image of `ids` outside `registered`
// with every other image of `ids`, as (smaller, larger) id pairs, without the pairs in `matched`
// and without repeats; nullopt when there would be more than max_pairs.
std::optional<ImagePairs> UnregisteredPairs(const std::vector<std::uint32_t>& ids, const std::set<std::uint32_t>& registered,
                             const ImagePairs& matched, std::size_t max_pairs);

// Connected pieces of the graph whose edges are `verified` pairs: piece index of each id in `ids`.
std::vector<int> ConnectedPieces(const std::vector<std::uint32_t>& ids, const ImagePairs& verified);

// Pairs that could join pieces: for every piece while there are two or more, its `per_piece` most
// similar pairs to images outside it that are not in `tried`.
ImagePairs BridgePairs(const Eigen::MatrixXf& similarity, const std::vector<std::uint32_t>& ids,
                       const std::vector<int>& piece, const ImagePairs& tried, int per_piece);

// Merges pair lists into (smaller, larger) pairs without repeats, keeping first occurrences' order.
ImagePairs UnionOfPairs(const std::vector<ImagePairs>& lists);

}  // namespace metricsfm
