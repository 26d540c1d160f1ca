// The renderer of one brick: it holds views of the fields (in the backend's memory), keeps what it
// derived from them (scalar copies, textures, block ranges, pre-integration tables) until the data or
// the transfer functions change, and renders a scene into a LocalImage.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>

#include "core/scene.h"
#include "exec/device.h"
#include "render/field.h"
#include "render/image.h"
#include "render/raycast.h"

namespace iris {

struct RenderOptions {
    // Alpha mode stops a ray once its transmittance falls below this: 1/512 leaves less than half an
    // 8-bit level unseen. 0 integrates every ray to its end (tests comparing bricks use that).
    float termination = 1.0f / 512;
    int table_size = 256;        // pre-integration table entries per axis
    // Progressive refinement: a preview renders width/factor x height/factor rays at factor x step.
    int preview_factor = 1;
    // GPU tuning: 6 caps the ray caster's registers so that six blocks of 128 threads fit on an SM
    // (28 % faster than the compiler's choice on an H100, docs/PERFORMANCE.md); 0 leaves them alone.
    int blocks_per_sm = 6;
    // A source's range that is not fixed resolves to these when given (the global range over all
    // ranks, render/range.h), else to the brick's own (its minimum and maximum, or its percentiles).
    std::array<std::optional<std::pair<float, float>>, kMaxSources> global_range;
};

// Milliseconds per phase of the last render.
struct RenderTimings {
    double prepare_ms = 0;   // derived copies, textures, block ranges (only when data changed)
    double texture_ms = 0;   // of prepare_ms: filling the textures' arrays
    int sources_prepared = 0;  // of which built anew (allocating) ...
    int sources_refilled = 0;  // ... and refilled in the memory of the step before
    double tables_ms = 0;    // transfer and pre-integration tables (only when a transfer function changed)
    double raycast_ms = 0;   // the ray casting kernel
    double readback_ms = 0;  // image to host
};

// Transfer functions on the backend (transfer and pre-integration tables), shareable by the renderers
// of one process so that bricks rendered one after another build each table once.
class TableCache;

class Renderer {
public:
    explicit Renderer(Backend backend, std::shared_ptr<TableCache> tables = nullptr);
    std::shared_ptr<TableCache> table_cache() const { return tables_; }
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    Backend backend() const { return backend_; }
    // The global grid and the brick this renderer draws; resets everything derived.
    void set_domain(Grid grid, Brick brick);
    // A field by name; its memory must belong to the backend and stay valid while rendering.
    void set_field(const std::string& name, const FieldView& view);
    // The fields' contents changed (a new simulation step): derived data is rebuilt on next use.
    void data_changed();

    LocalImage render(const Scene& scene, const RenderOptions& options = {});
    // The same render left where it was made (the backend's memory, valid until the next render), for
    // the GPU-resident compositor; render() is this plus the copy to the host.
    ResidentImage render_resident(const Scene& scene, const RenderOptions& options = {});
    // The brick's own min / max of a scene source (derived scalar over interior cells).
    std::pair<float, float> local_range(const Scene& scene, int source);
    // The brick's key histogram of a scene source (render/range.h): its interior cells by the 8 bits
    // of their value's ordered key at `shift`, among those whose higher bits are `prefix`.
    std::vector<unsigned long long> local_key_histogram(const Scene& scene, int source, uint32_t prefix, int shift);
    // The brick's cells of a scene source with values in [low, high], in `bins` equal bins (render/range.h).
    std::vector<unsigned long long> local_value_histogram(const Scene& scene, int source, float low, float high, int bins);
    // Which sampling a source would use ("direct", "derived", "texture") for this scene.
    std::string sampling_used(const Scene& scene, int source);
    const RenderTimings& timings() const { return timings_; }

private:
    struct Prepared;
    struct Tables;
    Prepared& prepare(const Scene& scene, int source);
    Tables& tables(const SourceSpec& source, float segment_length, int table_size);
    std::vector<unsigned long long> key_histogram(const Prepared& prepared, uint32_t prefix, int shift);
    // `entries` counters in histogram_, filled by `count` (a kernel), brought to the host.
    template <typename Count>
    std::vector<unsigned long long> counted(size_t entries, Count count);
    friend class TableCache;

    Backend backend_;
    Grid grid_;
    Brick brick_;
    std::map<std::string, FieldView> fields_;
    std::map<std::string, std::unique_ptr<Prepared>> prepared_;
    std::shared_ptr<TableCache> tables_;
    RenderTimings timings_;
    RenderTimings pending_;
    Buffer<Vec4> out_rgba_;  // kept between frames
    Buffer<float> out_depth_, out_maximum_;
    Buffer<uint8_t> block_flags_;
    Buffer<float> block_columns_;  // the block ranges' first pass, shared by the sources
    Buffer<unsigned long long> histogram_;  // local_key_histogram's counts
    Buffer<RenderParams> params_;  // preparation since the last render, reported with the next
};

// Guard layers a brick needs at its inner faces so that its share equals the whole render: segment
// ends reach step/2 cells past the brick, trilinear stencils half a cell more, and iso normals and
// gradient opacity another half cell.
int required_guard(const Scene& scene, const RenderOptions& options);

// A camera looking along -direction at the grid's centre from the distance at which the grid's
// corners reach `fill` of the half image (1: to the border).
CameraSpec framing_camera(Grid grid, Vec3 direction, Vec3 up, int width, int height, float fill, float fov_y_deg = 45);
// The thesis's chapter 7 view: an oblique bird's-eye view, the longest axis across the screen,
// the whole grid in the image (fill 0.9).
CameraSpec default_camera(Grid grid, int width, int height, float fov_y_deg = 45);

}  // namespace iris
