// Image streams: what feeds the golden model and every variant's testbench.
//
// A source is a directory of images (sorted by file name), a video file, a single image, or
// `synthetic[:SEED][:depth=N]` (the embedded default: procedural terrain with ground truth;
// with depth=N the ROI holds a texture of exactly N histogram keys). Frames are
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

// Where the ROI lies and how its histogram keys are made: the `lnt.*` parameters the synthetic
// depth texture is drawn for (the spec's defaults; `lnt-sim` passes the run's).
struct roi_geometry {
    int row = 176, col = 96;          // origin in the decimated image
    int rows_log2 = 6, cols_log2 = 7; // 2^P rows, 2^Q columns
    int shift = 3;                    // keys are the channels >> shift
};

struct stream_options {
    int width = 640;
    int height = 480;
    bool resize = false;
    int max_frames = -1;   // -1: the source's own length (synthetic: 30)
    std::string truth_dir; // ground-truth masks, one per image (any image extension)
    // A mask's file name from its image's, names without extension: `[IMAGE=]MASK`, each with
    // one `*` (e.g. "img_*=mask_*": img_332 -> mask_332; "mask_*": a -> mask_a). A mask named
    // like its image is taken too.
    std::string truth_name = "*";
    bool truth_invert = false;  // the masks mark obstacles (nonzero = not navigable)
    std::string roi_valid_file; // one verdict a frame: 1/0, valid/invalid; '#' comments
    // Told what is taken but worth a word, one line naming the file: an RGBA image's alpha
    // channel is ignored; the decoder warned about an image it decoded. A stream says each
    // kind for its first frame only. Unset: nothing is said.
    std::function<void(const std::string&)> warn;
    roi_geometry roi; // the synthetic source's depth texture is drawn into it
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

// `synthetic[:SEED][:depth=N]` read; stream_error naming the source when it is malformed.
struct synthetic_spec {
    uint32_t seed = synthetic_default_seed;
    int depth = 0; // 0: the terrain's own texture in the ROI
};
bool is_synthetic_source(const std::string& source);
synthetic_spec parse_synthetic_source(const std::string& source);
// The one spelling of a spec: "synthetic:SEED" or "synthetic:SEED:depth=N".
std::string synthetic_source_name(const synthetic_spec& spec);

// The deepest histogram the depth texture can give the ROI exactly: min(2^P, L) x
// min(2^Q, L^2) keys, L = 256 >> shift (4096 with the spec's defaults); 0 when shift < 3,
// where a bin is too narrow for the decimation's blending to stay inside it.
int synthetic_max_depth(const roi_geometry& roi);
// Paints the depth texture over the ROI's pixels of `frame` (and the ring of source pixels the
// decimation reads around it): after S1 the ROI holds exactly `depth` distinct keys, coloured
// from (seed, index). The ROI is ground in the truth mask. 1 <= depth <= synthetic_max_depth.
void paint_depth_texture(synthetic_frame& frame, uint32_t seed, int index, int depth,
                         const roi_geometry& roi);

} // namespace lnt::streams
