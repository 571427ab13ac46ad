#include "particle_buffer.hpp"

#include <algorithm>

namespace fountain::spray::kit {

size_t ParticleBuffer::add(const Eigen::Vector3d& x, const Eigen::Vector3d& v, double m) {
    for (int k = 0; k < 3; ++k) {
        position.push_back(x[k]);
        velocity.push_back(v[k]);
        position_prev.push_back(x[k]);
    }
    mass.push_back(m);
    for (int k = 0; k < kChannels; ++k) extra(k)->push_back(kDefaults[k]);
    id.push_back(next_id_++);
    fate.push_back(0);
    return mass.size() - 1;
}

void ParticleBuffer::reserve(size_t n) {
    position.reserve(3 * n);
    velocity.reserve(3 * n);
    position_prev.reserve(3 * n);
    mass.reserve(n);
    for (int k = 0; k < kChannels; ++k) extra(k)->reserve(n);
    id.reserve(n);
    fate.reserve(n);
}

ftn_particles* ParticleBuffer::view() {
    std::fill(fate.begin(), fate.end(), 0u);
    fate_count_ = 0;
    for (int k = 0; k < kChannels; ++k) channels_[k] = extra(k)->data();
    view_.struct_size = sizeof view_;
    view_.count = size();
    view_.position = position.data();
    view_.velocity = velocity.data();
    view_.mass = mass.data();
    view_.id = id.data();
    view_.position_prev = position_prev.data();
    view_.fate = fate.data();
    view_.fate_count = &fate_count_;
    view_.channels = channels_;
    view_.channel_count = kChannels;
    return &view_;
}

FateCounts ParticleBuffer::remove_fated() {
    FateCounts c;
    size_t out = 0;
    for (size_t i = 0; i < size(); ++i) {
        if (fate[i] == FTN_FATE_DRAINED) ++c.drained;
        else if (fate[i] == FTN_FATE_CULLED) ++c.culled;
        else if (fate[i] != FTN_FATE_STAY) ++c.other;
        if (fate[i] != FTN_FATE_STAY) continue;
        for (int k = 0; k < 3; ++k) {
            position[3 * out + k] = position[3 * i + k];
            velocity[3 * out + k] = velocity[3 * i + k];
            position_prev[3 * out + k] = position_prev[3 * i + k];
        }
        mass[out] = mass[i];
        for (int k = 0; k < kChannels; ++k) (*extra(k))[out] = (*extra(k))[i];
        id[out] = id[i];
        fate[out] = 0;
        ++out;
    }
    position.resize(3 * out);
    velocity.resize(3 * out);
    position_prev.resize(3 * out);
    mass.resize(out);
    for (int k = 0; k < kChannels; ++k) extra(k)->resize(out);
    id.resize(out);
    fate.resize(out);
    return c;
}

}  // namespace fountain::spray::kit
