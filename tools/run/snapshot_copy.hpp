// A frame's snapshot that owns its data: the particles, heightfields, wet
// maps and film fields copied out of the simulation, so the writer can
// work on the frame while the simulation steps the next ones. The scene
// meshes are not copied (they do not change during a run). view() points
// into the copy and stays valid as long as the copy lives.
#pragma once

#include "output/snapshot.hpp"

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace fountain {

class SnapshotCopy {
public:
    explicit SnapshotCopy(const output::Snapshot& from);
    SnapshotCopy(const SnapshotCopy&) = delete;
    SnapshotCopy& operator=(const SnapshotCopy&) = delete;

    const output::Snapshot& view() const { return view_; }
    size_t bytes() const { return bytes_; }  // the data copied

private:
    template <class T>
    const T* keep(const T* data, size_t n);
    const char* keep(const char* text);

    output::Snapshot view_;
    std::deque<std::vector<unsigned char>> arrays_;  // every copied array, stable in memory
    std::deque<std::string> names_;                  // geometry names of wet maps and films
    size_t bytes_ = 0;
};

}  // namespace fountain
