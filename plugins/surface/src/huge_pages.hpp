// Allocator for the big tables looked up at random by every particle (the
// triangle records, the wet map): on Linux, blocks of 1 MiB and more are
// 2 MiB aligned and marked for transparent huge pages, so a step's random
// accesses do not miss the TLB on every other particle. Contents and
// results are unchanged; only where the memory comes from.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace fountain::surface {

template <class T>
struct HugePageAllocator {
    using value_type = T;
    static constexpr size_t kHuge = size_t(2) << 20;

    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) {}

    T* allocate(size_t n) {
        size_t bytes = n * sizeof(T);
        if (bytes >= kHuge / 2) {
            size_t rounded = (bytes + kHuge - 1) / kHuge * kHuge;
            void* p = std::aligned_alloc(kHuge, rounded);
            if (!p) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
            madvise(p, rounded, MADV_HUGEPAGE);  // a hint: ignored where unsupported
#endif
            return static_cast<T*>(p);
        }
        return static_cast<T*>(::operator new(bytes, std::align_val_t(alignof(T) > 16 ? alignof(T) : 16)));
    }
    void deallocate(T* p, size_t n) {
        if (n * sizeof(T) >= kHuge / 2) std::free(p);
        else ::operator delete(p, std::align_val_t(alignof(T) > 16 ? alignof(T) : 16));
    }
    template <class U>
    bool operator==(const HugePageAllocator<U>&) const { return true; }
};

}  // namespace fountain::surface
