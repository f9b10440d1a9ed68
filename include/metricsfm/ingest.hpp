// The ingest stage: a folder of photos (or, later, a video) becomes a list of images with
// camera priors. Images are grouped into cameras by make, model and size; EXIF gives the focal
// length where it can.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "metricsfm/options.hpp"
#include "metricsfm/io/camera_models.hpp"

namespace metricsfm {

struct IngestOptions {
  bool recursive = false;
  // Photos whose header claims more pixels are skipped before decoding (phones reach 200 MP).
  double max_megapixels = 250;

  void Check() const;
  OptionList ToList() const;
};

struct InputImage {
  std::string name;             // path relative to the image folder, '/'-separated: the user's name, in every report
  std::string file;             // its safe name in the workspace's image folder: what COLMAP and dense see
  std::filesystem::path path;   // absolute path
  int width = 0, height = 0;    // stored pixel size (before EXIF orientation)
  std::string make, model;      // EXIF camera make and model, empty when absent
  // EXIF DateTimeOriginal with its sub-seconds, "YYYY:MM:DD HH:MM:SS.fff" (text order is time
  // order), empty when absent: the capture order that pair selection may follow.
  std::string capture_time;
  int orientation = 1;          // EXIF orientation tag (1 = upright), for the gravity prior
  double focal_px = 0;          // focal length prior in pixels
  bool focal_from_exif = false; // true when focal_px came from EXIF rather than the default
  std::uint32_t camera = 0;     // index into IngestResult::cameras, from 1
};

struct CameraGroup {
  std::uint32_t id = 0;
  std::string make, model;
  Camera camera;                // SIMPLE_RADIAL from the prior
  bool prior_focal_length = false;
};

struct IngestResult {
  std::vector<InputImage> images;       // sorted by name
  std::vector<CameraGroup> cameras;
  std::vector<std::string> warnings;    // skipped files, each naming the file and why
};

// Lists and checks the images under `dir` (JPEG, PNG, TIFF, HEIC/HEIF 8- or 10-bit). Non-images are skipped with a warning, corrupt images
// are skipped and named. Throws kBadInput when the folder is missing or holds fewer than two
// readable images.
IngestResult IngestImages(const std::filesystem::path& dir, const IngestOptions& options = {});

// The safe name of an image called `name`: ASCII letters, digits and ._- kept, anything else
// (spaces, newlines, other bytes) made '_', no component starting with '.'; ".jpg" appended for
// a decoded copy (HEIF, which COLMAP cannot read).
std::string SafeImageName(const std::string& name, bool decoded_copy = false);
// Sets every image's `file`: its safe name, numbered ("_2") where two names meet.
void AssignSafeNames(std::vector<InputImage>& images);
// Puts `image` into `folder` under its `file` name: a link to the user's file, or for HEIF a
// JPEG of the decoded pixels. Throws kBadInput naming the file when that fails.
void StageImage(const InputImage& image, const std::filesystem::path& folder);

// Video: keyframes chosen by image motion (a new keyframe once tracked features have moved by
// `min_motion` of the image width, or too few of them survive), the sharpest of the next few
// frames taken (variance of the Laplacian), written as JPEG into `frames_dir`, named by their
// timestamp in seconds ("000012.345.jpg") so that name order is time order.
struct VideoOptions {
  double min_motion = 0.03;     // median feature displacement, as a fraction of the image width
  double min_tracked = 0.5;     // fraction of features still tracked below which a keyframe is due
  int sharpness_window = 5;     // frames considered after each trigger
  int max_frames = 1000;        // cap on keyframes (evenly thinned beyond): a 10-minute walk at 0.36 m
  int jpeg_quality = 95;

  void Check() const;  // kUsage naming the option
  OptionList ToList() const;
};

struct VideoSummary {
  int frames_read = 0;
  int keyframes = 0;
  double duration_s = 0;
  double fps = 0;
};

// Extracts the keyframes of `video` into `frames_dir` (emptied first). Throws kBadInput when
// OpenCV cannot open or decode the file, or when fewer than two keyframes result.
VideoSummary ExtractKeyframes(const std::filesystem::path& video, const std::filesystem::path& frames_dir,
                              const VideoOptions& options = {});

// The focal length in pixels that EXIF implies for an image of `width` x `height`, or 0:
// from FocalLengthIn35mmFilm, else FocalLength with the focal-plane resolution.
struct ExifFocal {
  double focal_mm = 0, focal_35mm = 0;
  double plane_x_res = 0;   // pixels per unit on the sensor
  int plane_unit = 2;       // 2 = inch, 3 = cm, 4 = mm (EXIF FocalPlaneResolutionUnit)
  int plane_width = 0;      // image width the resolution refers to (0 = the image's own)
};
double FocalFromExif(const ExifFocal& exif, int width, int height);

}  // namespace metricsfm
