// Image streams: what feeds the golden model and every variant's testbench.
//
// A source is a directory of images (sorted by file name), a video file, a single image, or
// `synthetic[:SEED]` (the embedded default: procedural terrain with ground truth). Frames are
// W x H RGB; another size is an error unless `resize` is set (centre-crop to 4:3, then area
// resize). Errors are stream_error with one line naming the input. What the decoding libraries
// print themselves is not printed: an image decoder's message is quoted in the error (libpng's
// "Read Error") or in a warning (stream_options::warn); FFmpeg's log is off.
#pragma once

#include "lnt/types.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace lnt::streams {

class stream_error : public std::runtime_error {
  public:
    using std::runtime_error::runtime_error;
};

struct frame {
    int index = 0;
    std::string source; // file name, "video.mp4#12", or "synthetic:SEED#3"
    rgb_image image;
    std::optional<mask_image> truth; // 255 = navigable, where the stream has ground truth
    bool roi_valid = true;           // the proximity sensor's verdict on the ROI
};

struct stream_options {
    int width = 640;
    int height = 480;
    bool resize = false;
    int max_frames = -1;        // -1: the source's own length (synthetic: 30)
    std::string truth_dir;      // ground-truth masks, one per image (any image extension)
    // A mask's file name from its image's, names without extension: `[IMAGE=]MASK`, each with
    // one `*` (e.g. "img_*=mask_*": img_332 -> mask_332; "mask_*": a -> mask_a). A mask named
    // like its image is taken too.
    std::string truth_name = "*";
    bool truth_invert = false; // the masks mark obstacles (nonzero = not navigable)
    std::string roi_valid_file; // one verdict a frame: 1/0, valid/invalid; '#' comments
    // Told what is taken but worth a word, one line naming the file: an RGBA image's alpha
    // channel is ignored; the decoder warned about an image it decoded. A stream says each
    // kind for its first frame only. Unset: nothing is said.
    std::function<void(const std::string&)> warn;
};

class frame_stream {
  public:
    virtual ~frame_stream() = default;
    // Fills `f` with the next frame; false at the end of the stream.
    bool next(frame& f);
    const std::string& description() const { return description_; }

  protected:
    explicit frame_stream(std::string description) : description_(std::move(description)) {}
    virtual bool read(frame& f) = 0;

  private:
    friend std::unique_ptr<frame_stream> open_stream(const std::string&, const stream_options&);
    std::string description_;
    int produced_ = 0;
    int max_frames_ = -1;
    std::vector<bool> roi_valid_;
    std::string roi_valid_file_;
};

std::unique_ptr<frame_stream> open_stream(const std::string& source, const stream_options& opts);

// Loads one image file as a W x H frame (checks: exists, decodes, 8-bit, colour, size).
rgb_image load_frame_file(const std::string& path, const stream_options& opts);
// Loads a ground-truth mask (8-bit single channel or colour; nonzero = navigable, or with
// `invert` nonzero = obstacle).
mask_image load_truth_file(const std::string& path, int width, int height, bool resize,
                           bool invert = false);

// Parses a ROI-validity file; errors name the file and line.
std::vector<bool> read_roi_validity(const std::string& path);

// The embedded default stream.
struct synthetic_frame {
    rgb_image image;
    mask_image truth;
};
synthetic_frame render_synthetic(uint32_t seed, int index, int width, int height);
inline constexpr int synthetic_default_frames = 30;
inline constexpr uint32_t synthetic_default_seed = 1;

} // namespace lnt::streams
