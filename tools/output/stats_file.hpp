// OUT/stats.jsonl, one JSON record per line, written under a temporary name
// and renamed when the run completes, so no half-written file carries the
// final name. Written by OutputRun (tools/run) for the CLI and Python.
#pragma once

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace fountain {

class StatsFile {
public:
    // Starts stats.jsonl.part with `earlier` (the records a resumed run
    // carries on). They replace the old file in one rename, so a run killed
    // at any moment leaves them on disk for the next resume from the same
    // checkpoint. Throws output::OutputError if the folder cannot be written.
    explicit StatsFile(const std::filesystem::path& dir, const std::vector<std::string>& earlier = {});
    // Without commit() (an error, a signal that ends the process) the
    // temporary file is removed: no stats.jsonl.part is left behind, unless
    // keep() was called.
    ~StatsFile();
    StatsFile(const StatsFile&) = delete;
    StatsFile& operator=(const StatsFile&) = delete;
    void write(const std::string& line);
    // Hands the records written so far to the file system (a checkpoint
    // saved after this finds them in stats.jsonl.part even if the run dies).
    void flush();

    // A record; std::runtime_error naming the key if any number in it is
    // NaN or Inf (JSON has no such numbers: they would be written as null).
    void write(const nlohmann::ordered_json& record);
    // The line write(record) writes, with the same check (for a record
    // checked on one thread and written on another).
    static std::string line_of(const nlohmann::ordered_json& record);
    void commit();
    // Leave stats.jsonl.part in place if the file is never committed: its
    // records are what a resume from a checkpoint carries on (stats_before).
    void keep() { kept_ = true; }

private:
    std::filesystem::path final_, temp_;
    std::ofstream out_;
    bool committed_ = false, kept_ = false;
};

// The lines of DIR/stats.jsonl for frames <= frame (none if there is no
// such file), to carry into the stats of a run resumed at that frame. A
// DIR/stats.jsonl.part is read instead when there is one: it is left only by
// a run that was killed, and it is newer than any finished stats.jsonl.
std::vector<std::string> stats_before(const std::filesystem::path& dir, int frame);

}  // namespace fountain
