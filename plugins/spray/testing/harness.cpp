#include "harness.hpp"

#include "spray_module.hpp"

namespace fountain::spray::kit {

Harness::Harness() : desc(sdk::module_descriptor<SprayModule>()) {}

Harness::~Harness() {
    if (instance) desc->destroy(instance);
}

ftn_status Harness::create() {
    host.apply_defaults(*desc);
    std::vector<const char*> names;
    for (const std::string& n : handover) names.push_back(n.c_str());
    ftn_create_info info{};
    info.struct_size = sizeof info;
    info.instance_name = "spray";
    info.dt = dt;
    for (int k = 0; k < 3; ++k) {
        info.gravity[k] = gravity[k];
        info.bounds_min[k] = bounds_min[k];
        info.bounds_max[k] = bounds_max[k];
    }
    info.seed = 1;
    info.scene_dir = ".";
    info.handover_geometries = names.data();
    info.handover_geometry_count = uint32_t(names.size());
    info.wind = wind;
    const ftn_status s = desc->create(host.raw(), &info, &instance, err_, sizeof err_);
    error = s == FTN_OK ? "" : err_;
    return s;
}

ftn_status Harness::emit(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Vector3d>& v,
                         const std::vector<double>& m) {
    const size_t first = particles.size();
    for (size_t i = 0; i < x.size(); ++i) particles.add(x[i], v[i], m[i]);
    ftn_insert_info info{};
    info.struct_size = sizeof info;
    info.origin = FTN_INSERT_EMITTER;
    info.source = "test";
    info.time = time;
    const ftn_status s = desc->insert(instance, &info, particles.view(), first, x.size(), err_, sizeof err_);
    error = s == FTN_OK ? "" : err_;
    return s;
}

ftn_status Harness::step() {
    ftn_step_info info{};
    info.struct_size = sizeof info;
    info.dt = dt;
    info.time = time;
    info.step = step_index;
    info.seed = 1;
    for (int k = 0; k < 3; ++k) {
        info.gravity[k] = gravity[k];
        info.bounds_min[k] = bounds_min[k];
        info.bounds_max[k] = bounds_max[k];
    }
    const ftn_status s = desc->step(instance, &info, particles.view(), err_, sizeof err_);
    error = s == FTN_OK ? "" : err_;
    if (s == FTN_OK) {
        time += dt;
        ++step_index;
    }
    return s;
}

ftn_status Harness::run(int steps, FateCounts* total) {
    for (int i = 0; i < steps; ++i) {
        const ftn_status s = step();
        if (s != FTN_OK) return s;
        const FateCounts c = compact();
        if (total) {
            total->drained += c.drained;
            total->culled += c.culled;
            total->other += c.other;
        }
    }
    return FTN_OK;
}

}  // namespace fountain::spray::kit
