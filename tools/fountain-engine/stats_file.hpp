// OUT/stats.jsonl, one JSON record per line, written under a temporary name
// and renamed when the run completes, so no half-written file carries the
// final name. Shared by the CLI and Python's sim.run(out=...).
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace fountain {

class StatsFile {
public:
    // Throws output::OutputError if the folder cannot be written.
    explicit StatsFile(const std::filesystem::path& dir);
    void write(const std::string& line);
    void commit();

private:
    std::filesystem::path final_, temp_;
    std::ofstream out_;
};

}  // namespace fountain
