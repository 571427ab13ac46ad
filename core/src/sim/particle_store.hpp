// Host-owned struct-of-arrays storage for one particle module.
//
// Every channel lives in its own reference-counted buffer. Growing past the
// capacity allocates new buffers and copies; the old ones stay alive as long
// as someone (a Python view) holds their shared_ptr, so a view taken earlier
// never reads freed memory. Removal fills the holes with the last particles,
// so it costs what leaves, not what stays; the order it leaves is a pure
// function of the removed indices (deterministic), not the original order.
#pragma once

#include <fountain/plugin.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace fountain {

size_t scalar_size(uint32_t scalar);

struct ChannelBuffer {
    std::string name;
    uint32_t scalar = FTN_F64;
    uint32_t components = 1;
    double default_value = 0.0;
    std::shared_ptr<std::byte[]> data;  // capacity * components * scalar_size

    size_t stride() const { return components * scalar_size(scalar); }
};

class ParticleStore {
public:
    // Standard channels first, in this order, then the module's own.
    enum Standard : size_t { Position = 0, Velocity, Mass, Id, PositionPrev, StandardCount };

    explicit ParticleStore(const std::vector<ftn_channel_desc>& extra = {});

    size_t size() const { return size_; }
    size_t capacity() const { return capacity_; }
    size_t channel_count() const { return channels_.size(); }
    const ChannelBuffer& channel(size_t i) const { return channels_[i]; }
    // Index of a channel by name, or SIZE_MAX.
    size_t find(const std::string& name) const;

    double* position() { return typed<double>(Position); }
    double* velocity() { return typed<double>(Velocity); }
    double* mass() { return typed<double>(Mass); }
    uint64_t* id() { return typed<uint64_t>(Id); }
    double* position_prev() { return typed<double>(PositionPrev); }
    const double* position() const { return typed<double>(Position); }
    const double* velocity() const { return typed<double>(Velocity); }
    const double* mass() const { return typed<double>(Mass); }
    const uint64_t* id() const { return typed<uint64_t>(Id); }
    void* data(size_t channel) { return channels_[channel].data.get(); }
    const void* data(size_t channel) const { return channels_[channel].data.get(); }
    std::shared_ptr<std::byte[]> buffer(size_t channel) const { return channels_[channel].data; }

    // Append n particles with every channel at its default; returns the
    // index of the first. Pointers taken before may be invalidated.
    size_t append(size_t n);
    // Remove the particles at the given ascending indices: each hole takes
    // the last particle that stays.
    void remove(const std::vector<size_t>& removed);
    void clear() { size_ = 0; }

    // A view for the ABI; fate/fate_count/channels point into this store's
    // scratch, valid until the next append/compact.
    ftn_particles view();
    uint32_t* fate() { return fate_.data(); }
    size_t fate_count() const { return fate_count_; }
    void reset_fate();

    double total_mass() const;

private:
    template <class T>
    T* typed(size_t c) const {
        return reinterpret_cast<T*>(channels_[c].data.get());
    }
    void reserve(size_t n);

    std::vector<ChannelBuffer> channels_;
    std::vector<void*> extra_ptrs_;
    std::vector<uint32_t> fate_;
    size_t fate_count_ = 0;
    size_t size_ = 0;
    size_t capacity_ = 0;
};

}  // namespace fountain
