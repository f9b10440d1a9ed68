// synth: the synthetic furnished-room generator.
#include <cstdio>

#include "commands.hpp"
#include "metricsfm/error.hpp"
#include "metricsfm/synth.hpp"

namespace metricsfm::cli {

void AddSynth(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("synth", "Generate a synthetic furnished room with exact ground truth (docs/synth.md)");
  struct Options {
    std::string out, preset = "default", path, room_kind, room_shape, heights;
    std::uint64_t seed = 1;
    int images = 0, width = 0, height = 0, blur = 0, supersample = 0, jpeg = -1, rooms = -1;
    double fov = 0, k1 = 0, noise = -1, spacing = 0, room_min = 0, room_max = 0;
    bool exact = false, no_distractors = false;
  };
  auto o = std::make_shared<Options>();
  cmd->add_option("--out,-o", o->out, "Output folder")->required();
  cmd->add_option("--seed", o->seed, "Random seed (same seed, same bytes)")->capture_default_str();
  cmd->add_option("--preset", o->preset, "demo, default, video, collection or flat")->capture_default_str();
  cmd->add_option("--path", o->path, "Capture: walk, collection or video")->check(CLI::IsMember({"walk", "collection", "video"}));
  auto* images = cmd->add_option("--images", o->images, "Number of images (frames for video), 1 to 100000");
  cmd->add_option("--width", o->width, "Image width in pixels")->check(CLI::Range(16, 8192));
  cmd->add_option("--height", o->height, "Image height in pixels")->check(CLI::Range(16, 8192));
  cmd->add_option("--fov", o->fov, "Horizontal field of view, degrees")->check(CLI::Range(20.0, 120.0));
  cmd->add_option("--k1", o->k1, "Radial lens distortion (SIMPLE_RADIAL k)");
  cmd->add_option("--noise", o->noise, "Sensor noise sigma, grey levels")->check(CLI::Range(0.0, 50.0));
  cmd->add_option("--jpeg-quality", o->jpeg, "JPEG quality 1-100, 0 writes PNG")->check(CLI::Range(0, 100));
  cmd->add_option("--motion-blur", o->blur, "Sub-frames averaged per frame (video)")->check(CLI::Range(1, 16));
  cmd->add_option("--supersample", o->supersample, "s x s rays per pixel")->check(CLI::Range(1, 4));
  cmd->add_option("--scan-spacing", o->spacing, "Metres between scan.ply points")->check(CLI::Range(0.005, 1.0));
  cmd->add_option("--room-min", o->room_min, "Smallest room width/depth, metres")->check(CLI::Range(2.0, 30.0));
  cmd->add_option("--room-max", o->room_max, "Largest room width/depth, metres")->check(CLI::Range(2.0, 30.0));
  cmd->add_option("--room-kind", o->room_kind,
                  "Furnishing: mixed, office, meeting, kitchen_diner, living, bedroom, sparse, cluttered, nonstandard");
  cmd->add_option("--room-shape", o->room_shape, "Floor shape: rectangle, l (a full-height block in one corner) or chamfer (a corner cut off by a wall across it)");
  cmd->add_option("--rooms", o->rooms, "1: one room; 2-4: a flat of that many rooms; 0: a flat of 2-4 rooms from the seed")->check(CLI::Range(0, 4));
  cmd->add_option("--heights", o->heights,
                  "Furniture heights drawn from: generator (the generator's own table, the default) or surveyed "
                  "(measured pieces, apart from the scale stage's priors: the scale corpus's)")
      ->check(CLI::IsMember({"generator", "surveyed"}));
  cmd->add_flag("--exact-heights", o->exact, "Every furniture class exactly at its mean height");
  cmd->add_flag("--no-distractors", o->no_distractors, "No shelves, cabinets, clutter or windows");
  cmd->callback([o, images, &g] {
    g.Check();
    SynthConfig c = SynthPreset(o->preset);
    c.seed = o->seed;
    c.threads = g.threads;
    if (!o->path.empty()) c.path = o->path == "walk" ? CapturePath::kWalk : o->path == "video" ? CapturePath::kVideo : CapturePath::kCollection;
    if (images->count() > 0) c.num_images = o->images;
    if (o->width) c.width = o->width;
    if (o->height) c.height = o->height;
    if (o->fov) c.hfov_deg = o->fov;
    if (o->k1) c.k1 = o->k1;
    if (o->noise >= 0) c.noise_sigma = o->noise;
    if (o->jpeg >= 0) c.jpeg_quality = o->jpeg;
    if (o->blur) c.motion_blur_samples = o->blur;
    if (o->supersample) c.supersample = o->supersample;
    if (o->spacing) c.scan_spacing = o->spacing;
    if (o->room_min) c.min_width = o->room_min;
    if (o->room_max) c.max_width = o->room_max;
    if (!o->room_kind.empty()) c.room_kind = ParseRoomKind(o->room_kind);
    if (!o->room_shape.empty()) c.room_shape = ParseRoomShape(o->room_shape);
    if (o->rooms >= 0) c.rooms = o->rooms;
    // One end of the range given: the other follows it; both given: they must be in order (Check).
    if (o->room_min && !o->room_max && c.min_width > c.max_width) c.max_width = c.min_width;
    if (o->room_max && !o->room_min && c.min_width > c.max_width) c.min_width = c.max_width;
    c.Check();
    if (o->heights == "surveyed") c.heights = SurveyedFurnitureHeights();
    if (o->exact) c.heights.CollapseToMeans();
    if (o->no_distractors) c.distractors = false;
    WriteSynthDataset(c, o->out);
    std::printf("synth: wrote %d images, truth.json and scan.ply to %s\n", c.num_images, o->out.c_str());
  });
}

}  // namespace metricsfm::cli
