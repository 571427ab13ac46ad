// Writes every output the scene's `output` section switches on, one call
// per simulation frame. Layout under the output folder OUT:
//   preview/frame_NNNN.png        output.preview (on unless switched off)
//   spray/spray_NNNN.vdb          output.spray_vdb, all sets of drops together
//                                 (modules answering fountain.drops/1)
//   spray/spray_NNNN.ply          ... with spray_vdb.mesh
//   particles/MODULE_NNNN.ply     output.particles, one per particle set
//   pool/MODULE_NNNN.ply          output.pool_mesh, one per heightfield
//   wetmap/MODULE_NNNN.png        output.wetmap, one atlas per wet map
//   wetmap/MODULE_uv.obj          ... its mesh with atlas UVs, once
//   film/MODULE_NNNN.ply          output.film_mesh, one per film module
//   geometry/NAME.obj             output.geometry, every scene mesh, once
//   fountain.json                 the manifest: at the start and in finish()
//   preview.mp4                   finish(), with preview.video and ffmpeg
// Frames are written when frame % every == 0; NNNN is the frame number
// padded to four digits. Every failure is an OutputError naming the file.
#pragma once

#include "output/film_surface.hpp"
#include "output/manifest.hpp"
#include "output/output_error.hpp"
#include "output/snapshot.hpp"
#include "output/write_behind.hpp"
#include "run/run_timings.hpp"
#include "scene/output_settings.hpp"

#include <filesystem>
#include <memory>
#include <set>
#include <string>

namespace fountain::output {

// What this build can write (FOUNTAIN_WITH_PREVIEW / FOUNTAIN_WITH_OPENVDB).
bool build_has_preview();
bool build_has_openvdb();

// "frame_0007"-style names: prefix + frame padded to four digits.
std::string frame_name(const std::string& prefix, int frame);

class FrameWriter {
public:
    // Checks the settings up front (every >= 1, a usable camera, outputs this
    // build has) and creates the output folder; OutputError otherwise.
    // `start` is the state the run starts from: the automatic preview camera
    // frames it (and keeps that view for the whole run), output.geometry
    // writes its meshes, and OUT/fountain.json is written with no frames.
    FrameWriter(const OutputSettings& settings, std::filesystem::path out_dir, const RunInfo& run,
                const Snapshot& start);
    ~FrameWriter();
    FrameWriter(const FrameWriter&) = delete;
    FrameWriter& operator=(const FrameWriter&) = delete;

    // Whether write() writes anything for this frame (frame % every == 0).
    bool writes(int frame) const { return frame >= 0 && frame % settings_.every == 0; }
    // Whether write() reads more of a snapshot than its frame and time (some
    // per-frame file is switched on).
    bool reads_state() const {
        return settings_.preview.enabled || settings_.spray_vdb.enabled || settings_.particles ||
               settings_.pool_mesh || settings_.wetmap || settings_.film_mesh.enabled;
    }
    // Whether write() renders previews (output.preview).
    bool writes_previews() const { return settings_.preview.enabled; }
    // Whether write() reads a snapshot's film fields (output.film_mesh).
    bool reads_films() const { return settings_.film_mesh.enabled; }
    // Writes this frame's outputs if frame % every == 0.
    void write(const Snapshot& snapshot);
    // write() in two parts, for a pipeline: write_files() writes the
    // frame's files but its preview and returns what the preview draws
    // (the frame's film layers and spray surface; null when the frame has
    // no preview); write_preview() renders and writes the preview from it,
    // after write_files() of the same frame, the frames in order, on the
    // renderer's thread. The two may run on two threads at once (each
    // stage's timings are its own thread's).
    struct Water;
    std::shared_ptr<const Water> write_files(const Snapshot& snapshot);
    void write_preview(const Snapshot& snapshot, const Water& water);
    // The preview's renderer (an OSMesa context) belongs to the thread that
    // renders: open_renderer() makes it there (OutputError if it cannot),
    // close_renderer() ends it there. write() opens it on first use; the
    // destructor closes one left open.
    void open_renderer();
    void close_renderer() noexcept;
    // Rewrites OUT/fountain.json with the frames written; encodes
    // OUT/preview.mp4 when preview.video is set and ffmpeg is on PATH
    // (without ffmpeg a warning, never an error).
    void finish();
    const Manifest& manifest() const { return manifest_; }
    // Seconds in each stage so far (read when no write is in progress):
    // wall, and the writing thread's CPU.
    const WriterTimings& timings() const { return timings_; }
    const WriterTimings& cpu_timings() const { return cpu_timings_; }

    const std::filesystem::path& out_dir() const { return out_; }

private:
    void write_spray(const Snapshot& s, Water& water);
    void write_particles(const Snapshot& s);
    void write_pool(const Snapshot& s);
    void write_wetmaps(const Snapshot& s);
    void write_films(const Snapshot& s, Water& water);
    void write_geometry(const Snapshot& start);
    void encode_video();

    OutputSettings settings_;
    std::filesystem::path out_;
    struct Preview;  // the renderer, when this build has it
    std::unique_ptr<Preview> preview_;
    Manifest manifest_;
    PreviewSettings preview_camera_;  // settings.preview with the resolved camera
    FilmSurfacer film_surfacer_;
    std::set<std::string> obj_written_;  // wet-map modules whose MODULE_uv.obj exists
    WriterTimings timings_, cpu_timings_;
    WriteBehind write_behind_;  // the frames' large files out of the page cache once written
    int preview_frames_ = 0;
    int first_frame_ = -1, last_frame_ = -1;
    double first_time_ = 0.0, last_time_ = 0.0;
};

}  // namespace fountain::output
