#include "stats_file.hpp"

#include "output_error.hpp"

namespace fountain {

using output::OutputError;

StatsFile::StatsFile(const std::filesystem::path& dir) : final_(dir / "stats.jsonl"), temp_(dir / "stats.jsonl.part") {
    out_.open(temp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw OutputError("cannot write " + temp_.string());
}

void StatsFile::write(const std::string& line) {
    out_ << line << '\n';
    if (!out_) throw OutputError("writing " + temp_.string() + " failed (disk full?)");
}

void StatsFile::commit() {
    out_.close();
    if (!out_) throw OutputError("writing " + temp_.string() + " failed (disk full?)");
    std::error_code ec;
    std::filesystem::rename(temp_, final_, ec);
    if (ec) throw OutputError("cannot rename " + temp_.string() + ": " + ec.message());
}

}  // namespace fountain
