// The matching step's retrieval pairs (--matcher retrieval): a vocabulary of the collection's own
// features (cached in WS/vocabulary.bin for the same features and options), each image's bag of
// words, its k most similar images plus its capture neighbours (video order, or EXIF time when
// every photo has one), then rounds that try the most similar pairs between the pieces that
// verification left apart. Sequential pairing (a video) uses the same similarities to close loops:
// each image also with its most similar images beyond the sequential window.
#include <algorithm>
#include <cstring>
#include <map>
#include <optional>
#include <set>

#include "metricsfm/error.hpp"
#include "metricsfm/io/atomic_file.hpp"
#include "metricsfm/progress.hpp"
#include "metricsfm/sfm/retrieval.hpp"
#include "metricsfm/stopwatch.hpp"
#include "sparse_steps.hpp"

namespace fs = std::filesystem;

namespace metricsfm {
namespace {

constexpr char kMagic[8] = {'M', 'F', 'S', 'V', 'O', 'C', '1', '\n'};

template <typename T>
void Put(std::ofstream& out, const T& v) { out.write(reinterpret_cast<const char*>(&v), sizeof(T)); }
template <typename T>
bool Get(const std::string& bytes, std::size_t& at, T& v) {
  if (at + sizeof(T) > bytes.size()) return false;
  std::memcpy(&v, bytes.data() + at, sizeof(T));
  at += sizeof(T);
  return true;
}

// The vocabulary with the key of the features and options it was trained from: magic, key,
// coarse count, word count, descriptors trained on, first_word (coarse + 1 ints), the coarse
// centres, the words (floats, this machine's byte order: it is a cache, not an exchange format).
void WriteVocabulary(const fs::path& file, const Vocabulary& v, const std::string& key) {
  WriteFileAtomically(file, [&](std::ofstream& out) {
    out.write(kMagic, sizeof(kMagic));
    Put(out, static_cast<std::uint64_t>(key.size()));
    out.write(key.data(), static_cast<std::streamsize>(key.size()));
    Put(out, static_cast<std::uint64_t>(v.coarse.rows()));
    Put(out, static_cast<std::uint64_t>(v.words.rows()));
    Put(out, v.trained_on);
    for (int f : v.first_word) Put(out, static_cast<std::int32_t>(f));
    out.write(reinterpret_cast<const char*>(v.coarse.data()), static_cast<std::streamsize>(v.coarse.size() * sizeof(float)));
    out.write(reinterpret_cast<const char*>(v.words.data()), static_cast<std::streamsize>(v.words.size() * sizeof(float)));
  });
}

// nullopt when the file is missing, unreadable or made for other features: it is a cache.
std::optional<Vocabulary> ReadVocabulary(const fs::path& file, const std::string& key) {
  std::error_code ec;
  if (!fs::exists(file, ec)) return std::nullopt;
  const std::string bytes = ReadFileToString(file);
  std::size_t at = sizeof(kMagic);
  std::uint64_t key_size = 0, coarse = 0, words = 0;
  Vocabulary v;
  if (bytes.compare(0, sizeof(kMagic), std::string(kMagic, sizeof(kMagic))) != 0 || !Get(bytes, at, key_size) ||
      key_size != key.size() || bytes.compare(at, key.size(), key) != 0)
    return std::nullopt;
  at += key.size();
  if (!Get(bytes, at, coarse) || !Get(bytes, at, words) || !Get(bytes, at, v.trained_on) || coarse < 2 || words < coarse)
    return std::nullopt;
  for (std::uint64_t c = 0; c <= coarse; ++c) {
    std::int32_t f = 0;
    if (!Get(bytes, at, f) || f < (v.first_word.empty() ? 0 : v.first_word.back())) return std::nullopt;
    v.first_word.push_back(f);
  }
  if (v.first_word.front() != 0 || static_cast<std::uint64_t>(v.first_word.back()) != words ||
      bytes.size() - at != (coarse + words) * 128 * sizeof(float))
    return std::nullopt;
  v.coarse.resize(static_cast<Eigen::Index>(coarse), 128);
  v.words.resize(static_cast<Eigen::Index>(words), 128);
  std::memcpy(v.coarse.data(), bytes.data() + at, coarse * 128 * sizeof(float));
  std::memcpy(v.words.data(), bytes.data() + at + coarse * 128 * sizeof(float), words * 128 * sizeof(float));
  v.idf.assign(words, 1.f);
  return v;
}

// An even share of the training sample from every image.
DescriptorRows TrainingSample(const Database& db, const std::vector<std::uint32_t>& ids, const RetrievalOptions& opt) {
  const std::size_t per_image = (static_cast<std::size_t>(opt.training_descriptors) + ids.size() - 1) / ids.size();
  std::vector<DescriptorRows> parts;
  for (std::uint32_t id : ids) {
    const Descriptors d = db.ReadDescriptors(id);
    parts.push_back(UnitDescriptors(d, std::max<std::size_t>(1, (d.size() + per_image - 1) / per_image)));
  }
  return StackRows(parts);
}

std::vector<WordBag> DescribeImages(const Database& db, const std::vector<std::uint32_t>& ids, const Vocabulary& v,
                                    const RetrievalOptions& opt, int threads) {
  std::vector<WordBag> bags;
  Progress progress("retrieval", ids.size());
  const auto cap = static_cast<std::size_t>(opt.max_features);
  for (std::uint32_t id : ids) {
    const Descriptors d = db.ReadDescriptors(id);
    const DescriptorRows rows = UnitDescriptors(d, std::max<std::size_t>(1, (d.size() + cap - 1) / cap));
    bags.push_back(CountWords(AssignWords(v, rows, threads)));
    progress.Advance();
  }
  progress.Finish();
  return bags;
}

// Capture order, where the input has one: a video's keyframes are named by time; photos count
// only when every one carries an EXIF time. Empty otherwise.
std::vector<std::uint32_t> CaptureOrder(const SparseRun& run, const IngestResult& in, const std::vector<DatabaseImage>& images) {
  std::vector<std::pair<std::string, std::uint32_t>> keyed;
  std::map<std::string, std::string> time_of;
  for (const auto& im : in.images) time_of[im.file] = im.capture_time;
  const bool video = !run.opt.video.empty();
  for (const auto& im : images) {
    const auto it = time_of.find(im.name);
    if (!video && (it == time_of.end() || it->second.empty())) return {};
    keyed.emplace_back(video ? im.name : it->second + "|" + im.name, im.image_id);
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> order;
  for (const auto& k : keyed) order.push_back(k.second);
  return order;
}

ImagePairs VerifiedPairs(const Database& db) {
  ImagePairs out;
  for (const auto& [pair_id, rows] : db.TwoViewGeometryPairs())
    if (rows > 0) out.push_back(PairIdToImagePair(pair_id));
  return out;
}

// Every image's similarity to every other, from the cached vocabulary or one trained now.
Eigen::MatrixXf Similarities(SparseRun& run, const Database& db, const std::vector<std::uint32_t>& ids,
                             const std::string& fp_features, RetrievalFigures& fig) {
  const RetrievalOptions& opt = run.opt.retrieval;
  const Stopwatch clock;
  OptionList vocab_options;
  vocab_options.Add("branching", opt.branching).Add("training_descriptors", opt.training_descriptors);
  vocab_options.Add("kmeans_iterations", opt.kmeans_iterations);
  const std::string key = Fingerprint(fp_features + "|vocabulary:" + vocab_options.Text());
  std::optional<Vocabulary> cached = ReadVocabulary(run.ws.vocabulary(), key);
  fig.vocabulary_cached = cached.has_value();
  Vocabulary vocabulary;
  if (cached) {
    vocabulary = std::move(*cached);
  } else {
    RetrievalOptions train = opt;
    train.threads = run.threads;
    vocabulary = TrainVocabulary(TrainingSample(db, ids, opt), train);
    WriteVocabulary(run.ws.vocabulary(), vocabulary, key);
  }
  fig.words = static_cast<std::size_t>(vocabulary.words.rows());
  fig.vocabulary_seconds = clock.Seconds();
  std::vector<WordBag> bags = DescribeImages(db, ids, vocabulary, opt, run.threads);
  SetInverseFrequencies(vocabulary, bags);
  Eigen::MatrixXf similarity = BagSimilarities(bags, static_cast<int>(vocabulary.words.rows()));
  fig.retrieval_seconds = clock.Seconds();
  return similarity;
}

std::size_t CountVerified(const Database& db, const ImagePairs& pairs) {
  std::map<std::uint64_t, int> rows;
  for (const auto& [pair_id, n] : db.TwoViewGeometryPairs()) rows[pair_id] = n;
  std::size_t verified = 0;
  for (const auto& [a, b] : pairs) {
    const auto it = rows.find(ImagePairToPairId(a, b));
    verified += it != rows.end() && it->second > 0;
  }
  return verified;
}

}  // namespace

RetrievalFigures MatchWithRetrieval(SparseRun& run, const IngestResult& in, const std::string& fp_features,
                                    MatcherKind kind) {
  RetrievalFigures fig;
  const RetrievalOptions& opt = run.opt.retrieval;
  Database db(run.ws.database());
  db.ClearMatches();
  const std::vector<DatabaseImage> images = db.ReadImages();
  std::vector<std::uint32_t> ids;
  for (const auto& im : images) ids.push_back(im.image_id);  // name order, as ingested
  const Eigen::MatrixXf similarity = Similarities(run, db, ids, fp_features, fig);

  const bool video = !run.opt.video.empty();
  ImagePairs capture, similar;
  if (kind == MatcherKind::kSequential) {
    // The order is the names' (a video's keyframes are named by time): rows of `similarity` as they are.
    capture = SequentialPairs(ids, run.opt.sequential_overlap, true);
    const std::set<std::pair<std::uint32_t, std::uint32_t>> sequential(capture.begin(), capture.end());
    for (const auto& p : LoopPairs(similarity, ids, opt.loop_neighbours, run.opt.sequential_overlap))
      if (!sequential.count(p)) similar.push_back(p);
  } else {
    const std::vector<std::uint32_t> order = CaptureOrder(run, in, images);
    capture = order.empty() ? ImagePairs{}
            : video ? SequentialPairs(order, run.opt.sequential_overlap, true)
                    : SequentialPairs(order, opt.capture_neighbours, false);
    similar = MostSimilarPairs(similarity, ids, opt.neighbours);
  }
  ImagePairs tried = UnionOfPairs({capture, similar});
  fig.capture_pairs = capture.size();
  fig.retrieval_pairs = tried.size() - capture.size();
  MatchOptions mo = run.opt.match;
  mo.threads = run.threads;
  MatchAndVerify(db, tried, mo);
  if (kind == MatcherKind::kSequential) fig.loop_verified_pairs = CountVerified(db, similar);

  std::vector<int> piece = ConnectedPieces(ids, VerifiedPairs(db));
  for (int round = 0; round < opt.bridge_rounds; ++round) {
    const ImagePairs bridge = BridgePairs(similarity, ids, piece, tried, opt.bridge_pairs);
    if (bridge.empty()) break;
    MatchAndVerify(db, bridge, mo);
    tried.insert(tried.end(), bridge.begin(), bridge.end());
    fig.bridge_pairs += bridge.size();
    piece = ConnectedPieces(ids, VerifiedPairs(db));
  }
  fig.pieces = piece.empty() ? 0 : static_cast<std::size_t>(*std::max_element(piece.begin(), piece.end()) + 1);
  return fig;
}

// COLMAP's own: a vocabulary tree built from this database (WS/vocab_tree.bin), then its
// vocab_tree_matcher, or its sequential matcher with loop detection over the tree.
void MatchWithColmapVocabTree(SparseRun& run, int loop_images) {
  {
    Database db(run.ws.database());
    db.ClearMatches();
  }
  const std::string db_path = run.ws.database().string();
  const fs::path tree = run.ws.colmap_vocab_tree();
  const fs::path tmp = tree.string() + ".tmp";
  run.colmap.Run("matching", "vocab_tree_builder",
                 {"--database_path", db_path, "--vocab_tree_path", tmp.string(), "--num_visual_words",
                  std::to_string(run.opt.retrieval.branching * run.opt.retrieval.branching)},
                 run.run_opts);
  fs::rename(tmp, tree);
  const std::string threads = std::to_string(run.threads);
  if (loop_images > 0)
    run.colmap.Run("matching", "sequential_matcher",
                   {"--database_path", db_path, "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", threads,
                    "--SequentialMatching.overlap", std::to_string(run.opt.sequential_overlap),
                    "--SequentialMatching.quadratic_overlap", "1", "--SequentialMatching.loop_detection", "1",
                    "--SequentialMatching.loop_detection_period", "1", "--SequentialMatching.loop_detection_num_images",
                    std::to_string(loop_images), "--SequentialMatching.vocab_tree_path", tree.string()},
                   run.run_opts);
  else
    run.colmap.Run("matching", "vocab_tree_matcher",
                   {"--database_path", db_path, "--SiftMatching.use_gpu", "0", "--SiftMatching.num_threads", threads,
                    "--VocabTreeMatching.vocab_tree_path", tree.string(), "--VocabTreeMatching.num_images",
                    std::to_string(run.opt.retrieval.neighbours + 1)},
                   run.run_opts);
}

}  // namespace metricsfm
