// An allocator for the arrays a step reads at random (the contact regions,
// the broad phase's grid): those of 2 MiB or more are mapped on 2 MiB
// boundaries and offered to the kernel for huge pages (Linux's transparent
// huge pages on request), so that their lookups, spread over many
// megabytes, miss the TLB less. Smaller ones, and other systems, take the
// ordinary heap. Only the memory's placement changes, never its contents.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace fountain::spray {

template <class T>
struct HugePageAllocator {
    using value_type = T;
    static constexpr size_t kHuge = size_t(2) << 20;

    HugePageAllocator() = default;
    template <class U>
    HugePageAllocator(const HugePageAllocator<U>&) {}

    T* allocate(size_t n) {
        const size_t bytes = n * sizeof(T);
#if defined(__linux__)
        if (bytes >= kHuge) {
            const size_t size = rounded(bytes);
            // One page more than asked, so that a 2 MiB boundary lies within;
            // the ends beyond the aligned part are given back.
            void* raw = mmap(nullptr, size + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
            if (raw == MAP_FAILED) throw std::bad_alloc();
            const uintptr_t start = uintptr_t(raw), aligned = (start + kHuge - 1) / kHuge * kHuge;
            if (aligned > start) munmap(raw, aligned - start);
            if (aligned + size < start + size + kHuge) munmap(reinterpret_cast<void*>(aligned + size),
                                                              start + size + kHuge - (aligned + size));
            madvise(reinterpret_cast<void*>(aligned), size, MADV_HUGEPAGE);  // a hint: ignored where not allowed
            return reinterpret_cast<T*>(aligned);
        }
#endif
        return static_cast<T*>(::operator new(bytes, std::align_val_t(alignof(T))));
    }
    void deallocate(T* p, size_t n) {
#if defined(__linux__)
        if (n * sizeof(T) >= kHuge) {
            munmap(p, rounded(n * sizeof(T)));
            return;
        }
#endif
        ::operator delete(p, std::align_val_t(alignof(T)));
    }
    friend bool operator==(const HugePageAllocator&, const HugePageAllocator&) { return true; }
    friend bool operator!=(const HugePageAllocator&, const HugePageAllocator&) { return false; }

private:
    static size_t rounded(size_t bytes) { return (bytes + kHuge - 1) / kHuge * kHuge; }
};

// A vector on such memory.
template <class T>
using HugePageVector = std::vector<T, HugePageAllocator<T>>;

}  // namespace fountain::spray
