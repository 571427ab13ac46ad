// Drives the surface module through its C descriptor the way the host does:
// particle storage (standard + extra channels) owned here, insert / step /
// claim through the function pointers, leavers removed after each step.
#pragma once

#include "fake_host.hpp"
#include "surface_module.hpp"

#include <Eigen/Core>

#include <array>
#include <vector>

namespace fountain::surface::testing {

struct Left {  // a particle that left through a fate
    uint64_t id;
    uint32_t fate;
    Eigen::Vector3d position, velocity;
    double mass;
};

class Film {
public:
    Film(FakeHost& host, double dt, const Eigen::Vector3d& gravity = Eigen::Vector3d(0, 0, -9.81), uint64_t seed = 1,
         double bounds = 1e3);
    ~Film();
    Film(const Film&) = delete;
    Film& operator=(const Film&) = delete;

    // Appends a particle and calls insert() (origin FTN_INSERT_EMITTER unless given).
    uint64_t emit(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double mass,
                  uint32_t origin = FTN_INSERT_EMITTER, uint32_t tag = 0);
    void step();  // one step; particles with a fate move to left()
    void clear();

    size_t count() const { return mass_.size(); }
    Eigen::Vector3d position(size_t i) const { return {pos_[3 * i], pos_[3 * i + 1], pos_[3 * i + 2]}; }
    Eigen::Vector3d velocity(size_t i) const { return {vel_[3 * i], vel_[3 * i + 1], vel_[3 * i + 2]}; }
    Eigen::Vector3d position_prev(size_t i) const { return {prev_[3 * i], prev_[3 * i + 1], prev_[3 * i + 2]}; }
    uint32_t triangle(size_t i) const { return tri_[i]; }
    double thickness(size_t i) const { return thick_[i]; }  // the module's channel
    double u(size_t i) const { return uv_[2 * i]; }
    double v(size_t i) const { return uv_[2 * i + 1]; }
    void set_velocity(size_t i, const Eigen::Vector3d& v) {
        for (int k = 0; k < 3; ++k) vel_[3 * i + k] = v[k];
    }
    const std::vector<Left>& left() const { return left_; }
    size_t last_fate_count() const { return last_fate_count_; }
    double time() const { return time_; }

    // Entry test on candidate segments prev -> pos with velocities; returns
    // the tags (0 = not claimed) and rewrites pos / vel as the module does.
    std::vector<uint32_t> claim(std::vector<double>& prev, std::vector<double>& pos, std::vector<double>& vel,
                                std::vector<double>& mass);

    const ftn_module_desc& desc() const { return *desc_; }
    SurfaceModule& module() { return *static_cast<SurfaceModule*>(instance_); }
    void* instance() { return instance_; }

private:
    ftn_particles view();

    const ftn_module_desc* desc_;
    void* instance_ = nullptr;
    double dt_;
    Eigen::Vector3d gravity_;
    uint64_t seed_, step_ = 0, next_id_ = 1;
    double time_ = 0, bounds_;
    std::vector<double> pos_, vel_, mass_, prev_, uv_, thick_;
    std::vector<uint64_t> id_;
    std::vector<uint32_t> tri_, fate_;
    std::array<void*, 3> channels_{};
    std::vector<Left> left_;
    size_t last_fate_count_ = 0;
};

}  // namespace fountain::surface::testing
