#include "output/stats_file.hpp"

#include "output/output_error.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace fountain {

using output::OutputError;

StatsFile::StatsFile(const std::filesystem::path& dir, const std::vector<std::string>& earlier)
    : final_(dir / "stats.jsonl"), temp_(dir / "stats.jsonl.part") {
    if (!earlier.empty()) {
        // Truncating stats.jsonl.part and writing the records back would leave
        // a moment (and a buffer) in which a kill loses them.
        const std::filesystem::path staged = dir / ".stats.jsonl.part.tmp";
        {
            std::ofstream s(staged, std::ios::binary | std::ios::trunc);
            for (const std::string& line : earlier) s << line << '\n';
            s.close();
            if (!s) {
                std::error_code ec;
                std::filesystem::remove(staged, ec);
                throw OutputError("cannot write " + staged.string() + " (disk full?)");
            }
        }
        std::error_code ec;
        std::filesystem::rename(staged, temp_, ec);
        if (ec) {
            std::filesystem::remove(staged, ec);
            throw OutputError("cannot rename " + staged.string() + " to " + temp_.string());
        }
        out_.open(temp_, std::ios::binary | std::ios::app);
    } else {
        out_.open(temp_, std::ios::binary | std::ios::trunc);
    }
    if (!out_) throw OutputError("cannot write " + temp_.string());
}

StatsFile::~StatsFile() {
    if (committed_) return;
    out_.close();
    if (kept_) return;
    std::error_code ec;
    std::filesystem::remove(temp_, ec);
}

namespace {

void require_finite(const nlohmann::ordered_json& j, const std::string& path, const nlohmann::ordered_json& record) {
    if (j.is_object()) {
        for (auto it = j.begin(); it != j.end(); ++it) require_finite(it.value(), path.empty() ? it.key() : path + "." + it.key(), record);
    } else if (j.is_array()) {
        for (size_t i = 0; i < j.size(); ++i) require_finite(j[i], path + "[" + std::to_string(i) + "]", record);
    } else if (j.is_number_float() && !std::isfinite(j.get<double>())) {
        throw std::runtime_error("frame " + (record.contains("frame") ? record["frame"].dump() : std::string("?")) +
                                 ": the simulation's " + path + " is " + std::to_string(j.get<double>()) +
                                 " (not finite); stopped before writing it to stats.jsonl");
    }
}

}  // namespace

std::string StatsFile::line_of(const nlohmann::ordered_json& record) {
    require_finite(record, "", record);
    return record.dump();
}

void StatsFile::write(const nlohmann::ordered_json& record) { write(line_of(record)); }

void StatsFile::write(const std::string& line) {
    out_ << line << '\n';
    if (!out_) throw OutputError("writing " + temp_.string() + " failed (disk full?)");
}

void StatsFile::flush() {
    out_.flush();
    if (!out_) throw OutputError("writing " + temp_.string() + " failed (disk full?)");
}

void StatsFile::commit() {
    out_.close();
    if (!out_) throw OutputError("writing " + temp_.string() + " failed (disk full?)");
    std::error_code ec;
    std::filesystem::rename(temp_, final_, ec);
    if (ec) throw OutputError("cannot rename " + temp_.string() + ": " + ec.message());
    committed_ = true;
}

std::vector<std::string> stats_before(const std::filesystem::path& dir, int frame) {
    std::vector<std::string> lines;
    std::error_code ec;
    const bool killed = std::filesystem::exists(dir / "stats.jsonl.part", ec);
    std::ifstream in(dir / (killed ? "stats.jsonl.part" : "stats.jsonl"));
    std::string line;
    while (std::getline(in, line)) {
        // Records start {"frame":N, (Simulation::stats); anything else ends the carry.
        const std::string key = "{\"frame\":";
        if (line.compare(0, key.size(), key) != 0) break;
        char* end = nullptr;
        const long long f = std::strtoll(line.c_str() + key.size(), &end, 10);
        if (end == line.c_str() + key.size() || f > frame) break;
        lines.push_back(line);
    }
    return lines;
}

}  // namespace fountain
