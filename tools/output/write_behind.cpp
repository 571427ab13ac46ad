#include "output/write_behind.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace fountain::output {
namespace {

// Linux's POSIX_FADV_DONTNEED starts the writeback of a file's dirty pages
// and drops those already clean (the ones still being written stay).
void drop_pages(int fd) {
#if defined(POSIX_FADV_DONTNEED)
    (void)::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
#else
    (void)fd;
#endif
}

}  // namespace

WriteBehind::~WriteBehind() {
    for (const int fd : open_) {
        drop_pages(fd);
        ::close(fd);
    }
}

void WriteBehind::add(const std::filesystem::path& file) {
#if defined(POSIX_FADV_DONTNEED)
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return;
    struct stat st;
    if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || size_t(st.st_size) < kMinBytes) {
        ::close(fd);
        return;
    }
    drop_pages(fd);  // the writeback starts
    open_.push_back(fd);
    if (open_.size() > kPending) {
        const int old = open_.front();
        open_.pop_front();
        drop_pages(old);  // written by now (or its pages stay)
        ::close(old);
    }
#else
    (void)file;
#endif
}

}  // namespace fountain::output
