#include "sim/particle_store.hpp"

#include <fountain/running_sum.hpp>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace fountain {

size_t scalar_size(uint32_t scalar) {
    if (const uint32_t size = ftn_scalar_size(scalar)) return size;
    throw std::invalid_argument("unknown channel scalar type " + std::to_string(scalar));
}

namespace {

ChannelBuffer make_channel(std::string name, uint32_t scalar, uint32_t components, double def = 0.0) {
    ChannelBuffer c;
    c.name = std::move(name);
    c.scalar = scalar;
    c.components = components;
    c.default_value = def;
    return c;
}

// Write `value` as channel c's scalar type into n*components slots at dst.
void fill_default(const ChannelBuffer& c, std::byte* dst, size_t n) {
    size_t count = n * c.components;
    switch (c.scalar) {
        case FTN_F32: std::fill_n(reinterpret_cast<float*>(dst), count, static_cast<float>(c.default_value)); break;
        case FTN_F64: std::fill_n(reinterpret_cast<double*>(dst), count, c.default_value); break;
        case FTN_U32: std::fill_n(reinterpret_cast<uint32_t*>(dst), count, static_cast<uint32_t>(c.default_value)); break;
        case FTN_I32: std::fill_n(reinterpret_cast<int32_t*>(dst), count, static_cast<int32_t>(c.default_value)); break;
        case FTN_U64: std::fill_n(reinterpret_cast<uint64_t*>(dst), count, static_cast<uint64_t>(c.default_value)); break;
    }
}

}  // namespace

ParticleStore::ParticleStore(const std::vector<ftn_channel_desc>& extra) {
    channels_.push_back(make_channel("position", FTN_F64, 3));
    channels_.push_back(make_channel("velocity", FTN_F64, 3));
    channels_.push_back(make_channel("mass", FTN_F64, 1));
    channels_.push_back(make_channel("id", FTN_U64, 1));
    channels_.push_back(make_channel("position_prev", FTN_F64, 3));
    for (const ftn_channel_desc& d : extra) {
        if (!d.name || !*d.name) throw std::invalid_argument("a channel has no name");
        if (d.components < 1 || d.components > 4)
            throw std::invalid_argument(std::string("channel '") + d.name + "' must have 1 to 4 components");
        if (find(d.name) != SIZE_MAX) throw std::invalid_argument(std::string("channel '") + d.name + "' declared twice");
        scalar_size(d.scalar);
        channels_.push_back(make_channel(d.name, d.scalar, d.components, d.default_value));
    }
    extra_ptrs_.resize(channels_.size() - StandardCount, nullptr);
    reserve(1024);
}

size_t ParticleStore::find(const std::string& name) const {
    for (size_t i = 0; i < channels_.size(); ++i)
        if (channels_[i].name == name) return i;
    return SIZE_MAX;
}

void ParticleStore::reserve(size_t n) {
    if (n <= capacity_) return;
    size_t cap = std::max(n, capacity_ * 2);
    for (ChannelBuffer& c : channels_) {
        // A fresh buffer each time: an old one may still be viewed from Python.
        std::shared_ptr<std::byte[]> fresh(new std::byte[cap * c.stride()]);
        if (size_) std::memcpy(fresh.get(), c.data.get(), size_ * c.stride());
        c.data = std::move(fresh);
    }
    capacity_ = cap;
}

size_t ParticleStore::append(size_t n) {
    size_t first = size_;
    reserve(size_ + n);
    for (const ChannelBuffer& c : channels_) fill_default(c, c.data.get() + first * c.stride(), n);
    size_ += n;
    return first;
}

void ParticleStore::remove(const std::vector<size_t>& removed) {
    if (removed.empty()) return;
    size_t end = size_;       // particles at [end, size_) are gone or moved
    size_t tail = removed.size();  // removed[tail - 1] is the last removed not yet passed from the end
    for (size_t r = 0; r < removed.size(); ++r) {
        size_t hole = removed[r];
        if (hole >= end) break;  // the rest were at the end already
        // The last particle that stays: skip removed ones at the end.
        while (end > hole && tail > r && removed[tail - 1] == end - 1) {
            --end;
            --tail;
        }
        if (end <= hole) break;
        size_t last = end - 1;
        if (last != hole)
            for (ChannelBuffer& c : channels_) {
                size_t st = c.stride();
                std::memcpy(c.data.get() + hole * st, c.data.get() + last * st, st);
            }
        --end;
    }
    size_ -= removed.size();
}

void ParticleStore::reset_fate() {
    if (fate_.size() < size_) fate_.resize(std::max(size_, fate_.size() * 2));
    if (size_) std::memset(fate_.data(), 0, size_ * sizeof(uint32_t));  // an empty store has no buffer
    fate_count_ = 0;
}

ftn_particles ParticleStore::view() {
    if (fate_.size() < size_) reset_fate();
    for (size_t j = 0; j < extra_ptrs_.size(); ++j) extra_ptrs_[j] = channels_[StandardCount + j].data.get();
    ftn_particles p{};
    p.struct_size = sizeof p;
    p.count = size_;
    p.position = position();
    p.velocity = velocity();
    p.mass = mass();
    p.id = id();
    p.position_prev = position_prev();
    p.fate = fate_.data();
    p.fate_count = &fate_count_;
    p.channels = extra_ptrs_.data();
    p.channel_count = static_cast<uint32_t>(extra_ptrs_.size());
    return p;
}

double ParticleStore::total_mass() const {
    // On one thread in a fixed order (the sum must not depend on the thread
    // count), with the rounding carried (10M equal masses summed plainly
    // come out 1.8e-10 short): four running sums, particle i into sum i % 4,
    // so that four chains of additions overlap, then the four in order.
    const double* m = mass();
    RunningSum lane[4];
    size_t i = 0;
    for (; i + 4 <= size_; i += 4)
        for (int k = 0; k < 4; ++k) lane[k].add(m[i + k]);
    for (; i < size_; ++i) lane[i % 4].add(m[i]);
    RunningSum total;
    for (const RunningSum& l : lane) total.add(l.sum), total.add(l.carry);
    return total.value();
}

}  // namespace fountain
