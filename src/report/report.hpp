// Run outputs: per-frame JSON records, masks and overlays, written so that a failed run
// leaves nothing half-written (everything goes to a staging directory renamed at the end).
#pragma once

#include "lnt/golden.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>

namespace lnt::report {

struct frame_quality {
    double float_diff = 0;           // fraction of pixels where integer and float masks differ
    std::optional<double> iou;       // integer mask vs ground truth
    std::optional<double> iou_float; // float mask vs ground truth
};

// FNV-1a over the mask bytes: a compact fingerprint for regression baselines.
std::string mask_hash(const mask_image& m);

// One frames.jsonl record (the CLI contract: frame, source, horizon, roi_mean, roi_var,
// hist_depth, kmeans_iters, navigable, lut, plus the work counts and quality).
nlohmann::json frame_record(const frame_result& r, const std::string& source,
                            const std::optional<frame_quality>& q);
nlohmann::json lut_json(const std::vector<learned_model>& lut);
nlohmann::json lut_actions_json(const lut_actions& a);

// Navigable pixels tinted green, the horizon (2h in full resolution) drawn in red.
rgb_image overlay(const rgb_image& frame, const mask_image& mask, int horizon);

void write_mask_png(const std::string& path, const mask_image& m);
void write_rgb_png(const std::string& path, const rgb_image& img);

// DIR/<name> built in a staging directory next to it, moved into place by commit();
// destroyed without commit, it removes the staging directory.
class staged_dir {
  public:
    staged_dir(const std::string& out_dir, const std::string& name);
    ~staged_dir();
    staged_dir(const staged_dir&) = delete;
    staged_dir& operator=(const staged_dir&) = delete;

    std::string path(const std::string& relative) const; // inside the staging directory
    void make_subdir(const std::string& relative) const;
    std::string final_path() const { return final_; }
    void commit();

  private:
    std::string out_dir_;
    std::string staging_;
    std::string final_;
    bool created_out_dir_ = false;
    bool committed_ = false;
};

// Renames the directory `built` to `final_path`, replacing what was there (kept if the rename
// fails). staged_dir::commit does this; a run that builds a directory elsewhere (a child
// process's output) moves it into place with it.
void move_into_place(const std::string& built, const std::string& final_path);

// Writes text to a file atomically (temporary name, then rename).
void write_text_atomic(const std::string& path, const std::string& text);

} // namespace lnt::report
