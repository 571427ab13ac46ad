#include "film_harness.hpp"

#include <fountain/module.hpp>

#include <stdexcept>

namespace fountain::surface::testing {

Film::Film(FakeHost& host, double dt, const Eigen::Vector3d& gravity, uint64_t seed, double bounds)
    : desc_(sdk::module_descriptor<SurfaceModule>()), dt_(dt), gravity_(gravity), seed_(seed), bounds_(bounds) {
    host.merge_defaults(*desc_);
    ftn_create_info info{};
    info.struct_size = sizeof info;
    info.instance_name = "film";
    info.dt = dt;
    for (int k = 0; k < 3; ++k) {
        info.gravity[k] = gravity[k];
        info.bounds_min[k] = -bounds;
        info.bounds_max[k] = bounds;
    }
    info.seed = seed;
    char err[512] = "";
    if (desc_->create(host.raw(), &info, &instance_, err, sizeof err) != FTN_OK)
        throw std::runtime_error(std::string("create failed: ") + err);
}

Film::~Film() {
    if (instance_) desc_->destroy(instance_);
}

ftn_particles Film::view() {
    ftn_particles p{};
    p.struct_size = sizeof p;
    p.count = mass_.size();
    p.position = pos_.data();
    p.velocity = vel_.data();
    p.mass = mass_.data();
    p.id = id_.data();
    p.position_prev = prev_.data();
    p.fate = fate_.data();
    p.fate_count = &last_fate_count_;
    channels_ = {tri_.data(), uv_.data(), thick_.data()};
    p.channels = channels_.data();
    p.channel_count = 3;
    return p;
}

uint64_t Film::emit(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double mass, uint32_t origin, uint32_t tag) {
    size_t i = mass_.size();
    for (int k = 0; k < 3; ++k) {
        pos_.push_back(p[k]);
        vel_.push_back(v[k]);
        prev_.push_back(0);
    }
    mass_.push_back(mass);
    id_.push_back(next_id_++);
    tri_.push_back(FTN_NONE);  // the channels' declared defaults
    uv_.insert(uv_.end(), {0.0, 0.0});
    thick_.push_back(0.0);
    fate_.push_back(0);
    ftn_insert_info info{};
    info.struct_size = sizeof info;
    info.origin = origin;
    info.source = "test";
    info.tags = tag ? &tag : nullptr;
    info.time = time_;
    ftn_particles view_ = view();
    char err[512] = "";
    if (desc_->insert(instance_, &info, &view_, i, 1, err, sizeof err) != FTN_OK)
        throw std::runtime_error(std::string("insert failed: ") + err);
    return id_.back();
}

void Film::step() {
    std::fill(fate_.begin(), fate_.end(), 0u);
    ftn_step_info info{};
    info.struct_size = sizeof info;
    info.dt = dt_;
    info.time = time_;
    info.step = step_;
    info.seed = seed_;
    for (int k = 0; k < 3; ++k) {
        info.gravity[k] = gravity_[k];
        info.bounds_min[k] = -bounds_;
        info.bounds_max[k] = bounds_;
    }
    ftn_particles p = view();
    last_fate_count_ = 0;
    char err[512] = "";
    if (desc_->step(instance_, &info, &p, err, sizeof err) != FTN_OK)
        throw std::runtime_error(std::string("step failed: ") + err);
    ++step_;
    time_ += dt_;
    // Compact: move leavers out, in order. As the host does, nothing is
    // scanned when the module reports no fates, and particles before the
    // first leaver stay where they are.
    if (last_fate_count_ == 0) return;
    size_t w = 0;
    while (w < mass_.size() && fate_[w] == 0) ++w;
    for (size_t i = w; i < mass_.size(); ++i) {
        if (fate_[i] != 0) {
            left_.push_back({id_[i], fate_[i], position(i), velocity(i), mass_[i]});
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            pos_[3 * w + k] = pos_[3 * i + k];
            vel_[3 * w + k] = vel_[3 * i + k];
            prev_[3 * w + k] = prev_[3 * i + k];
        }
        uv_[2 * w] = uv_[2 * i];
        uv_[2 * w + 1] = uv_[2 * i + 1];
        mass_[w] = mass_[i];
        id_[w] = id_[i];
        tri_[w] = tri_[i];
        thick_[w] = thick_[i];
        ++w;
    }
    pos_.resize(3 * w), vel_.resize(3 * w), prev_.resize(3 * w), uv_.resize(2 * w);
    mass_.resize(w), id_.resize(w), tri_.resize(w), fate_.resize(w), thick_.resize(w);
}

void Film::clear() {
    pos_.clear(), vel_.clear(), prev_.clear(), uv_.clear();
    mass_.clear(), id_.clear(), tri_.clear(), fate_.clear(), thick_.clear();
}

std::vector<uint32_t> Film::claim(std::vector<double>& prev, std::vector<double>& pos, std::vector<double>& vel,
                                  std::vector<double>& mass) {
    ftn_particles p{};
    p.struct_size = sizeof p;
    p.count = mass.size();
    p.position = pos.data();
    p.velocity = vel.data();
    p.mass = mass.data();
    p.position_prev = prev.data();
    std::vector<uint32_t> claims(mass.size(), 0);
    ftn_claim_info info{};
    info.struct_size = sizeof info;
    info.port = SurfaceModule::kImpactPort;
    info.source = "spray";
    info.source_type = "spray";
    info.dt = dt_;
    size_t claimed = 0;
    char err[512] = "";
    if (desc_->claim(instance_, &info, &p, claims.data(), &claimed, err, sizeof err) != FTN_OK)
        throw std::runtime_error(std::string("claim failed: ") + err);
    size_t nonzero = 0;
    for (uint32_t c : claims) nonzero += c != 0;
    if (nonzero != claimed) throw std::runtime_error("claim count does not match the claims");
    return claims;
}

}  // namespace fountain::surface::testing
