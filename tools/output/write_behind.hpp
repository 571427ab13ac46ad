// Write-behind for a run's large finished files: each one's pages are
// handed to the disk's writeback as soon as it is complete, and dropped from
// the page cache a few files later, once written. The bytes of the files
// do not change; only where their pages are kept.
//
// Why: a run writes gigabytes of frames (the high wedge shot: 240 spray
// `.vdb` files of about 5 MB), and left in the page cache each file takes
// fresh memory pages. Where the machine's memory is lent by a host that
// takes free pages back (a VM with free page reporting), every fresh page
// costs the kernel's copy a fault in the host: that copy was most of the
// writer's time for the spray files. Pages dropped a few files on come
// back from the kernel's free lists still backed.
#pragma once

#include <cstddef>
#include <deque>
#include <filesystem>

namespace fountain::output {

class WriteBehind {
public:
    // Files under this size are left to the kernel as they are.
    static constexpr size_t kMinBytes = size_t(1) << 20;
    // Finished files whose writeback may still be going on.
    static constexpr size_t kPending = 4;

    WriteBehind() = default;
    ~WriteBehind();
    WriteBehind(const WriteBehind&) = delete;
    WriteBehind& operator=(const WriteBehind&) = delete;

    // After `file` is complete (renamed into place): starts its writeback and
    // drops the pages of the file kPending files before it. Advice only: a
    // file that cannot be opened, or a system without the advice, changes
    // nothing.
    void add(const std::filesystem::path& file);

    size_t pending() const { return open_.size(); }

private:
    std::deque<int> open_;  // descriptors of the pending files, oldest first
};

}  // namespace fountain::output
