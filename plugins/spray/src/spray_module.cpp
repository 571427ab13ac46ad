#include "spray_module.hpp"

#include <cmath>
#include <cstddef>
#include <cstring>
#include <set>
#include <sstream>

namespace fountain::spray {

namespace {

// In the order of info().channels.
constexpr uint32_t kAgeChannel = 0, kDragScaleChannel = 2, kBreakupAgeChannel = 3, kContactChannel = 5;

std::string vec_text(const double* p) {
    std::ostringstream s;
    s << '(' << p[0] << ", " << p[1] << ", " << p[2] << ')';
    return s.str();
}

bool finite3(const double* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

const char* origin_text(uint32_t origin) {
    switch (origin) {
        case FTN_INSERT_EMITTER: return "emitter";
        case FTN_INSERT_TRANSFER: return "module";
        case FTN_INSERT_SCRIPT: return "script";
        default: return "source";
    }
}

Material material_of(const ftn_mesh& m, const std::string& prefix) {
    const std::string name = m.name ? m.name : "?";
    if (!(m.restitution >= 0 && m.restitution <= 1))
        throw sdk::Error(prefix + "geometry '" + name + "' has restitution " + std::to_string(m.restitution) +
                         ", outside [0, 1]");
    if (!(m.friction >= 0))
        throw sdk::Error(prefix + "geometry '" + name + "' has negative or NaN friction " + std::to_string(m.friction));
    return Material{m.restitution, m.friction, m.sink != 0};
}

}  // namespace

sdk::ModuleInfo SprayModule::info() {
    sdk::ModuleInfo mi;
    mi.id = "org.fountain.spray";
    mi.type = "spray";
    mi.version = {1, 0, 0};
    mi.doc = "Free-flying water particles: exact ballistic flight with optional air drag, segment casts against "
             "the scene meshes through Bullet (no tunnelling at any speed), bounces with restitution and Coulomb "
             "friction, sinks, bounds and lifetime culling.";
    mi.kind = FTN_MODULE_PARTICLES;
    mi.flags = FTN_MODULE_WRITES_PREV;
    mi.params = schema();
    mi.channels = {
        {"age", FTN_F64, 1, 0.0, "Time since the particle entered spray, s."},
        {"diameter", FTN_F64, 1, 0.0, "Diameter of the drops a particle stands for, m (0: not given; set by nozzles)."},
        {"drag_scale", FTN_F64, 1, 1.0, "Times the module's drag for this particle (nozzles: finer drops drag more)."},
        {"breakup_age", FTN_F64, 1, 0.0, "No drag until the particle is this old: a jet's coherent column, s."},
        {"white_water", FTN_F64, 1, 0.0, "1 for aerated water (foam nozzles), else 0."},
        {"contact", FTN_U32, 1, double(kNoContact),
         "The collider triangle of the particle's last hit, and whether it rests on that face (the spray's own "
         "state; 4294967295: none)."},
    };
    mi.capabilities = {FTN_CAP_DROPS};
    return mi;
}

const void* SprayModule::capability(const char* id) const {
    static const ftn_drops_api drops{sizeof(ftn_drops_api), 1000.0};  // fresh water, kg/m^3
    return id && std::strcmp(id, FTN_CAP_DROPS) == 0 ? &drops : nullptr;
}

SprayModule::SprayModule(const sdk::Host& host, const ftn_create_info& info)
    : name_(info.instance_name ? info.instance_name : "spray"), params_(read(host)) {
    std::set<std::string> handover;
    for (uint32_t i = 0; i < info.handover_geometry_count; ++i)
        if (info.handover_geometries && info.handover_geometries[i]) handover.insert(info.handover_geometries[i]);

    const std::vector<ftn_mesh> all = host.geometries();
    std::vector<ColliderSpec> specs;
    std::string used;
    if (!params_.colliders) {
        for (const ftn_mesh& m : all) {
            if (handover.count(m.name)) continue;
            specs.push_back({m, material_of(m, error_prefix())});
        }
    } else {
        for (const ColliderChoice& ch : *params_.colliders) {
            const ftn_mesh* found = nullptr;
            std::string names;
            for (const ftn_mesh& m : all) {
                if (ch.name == m.name) found = &m;
                names += (names.empty() ? "" : ", ") + std::string(m.name);
            }
            const std::string loc = host.where(ch.path);
            const std::string at = (loc.empty() ? "" : loc + ": ") + error_prefix() + "'" + ch.path + "': ";
            if (!found)
                throw sdk::Error(at + "unknown geometry '" + ch.name + "' (scene geometries: " +
                                 (names.empty() ? "none" : names) + ")");
            if (handover.count(ch.name))
                throw sdk::Error(at + "geometry '" + ch.name +
                                 "' belongs to a module that claims spray through an entry transition; spray must "
                                 "pass through it, so it cannot be a collider");
            Material mat = material_of(*found, error_prefix());
            if (ch.restitution) mat.restitution = *ch.restitution;
            if (ch.friction) mat.friction = *ch.friction;
            if (ch.sink) mat.sink = *ch.sink;
            specs.push_back({*found, mat});
        }
    }
    for (const ColliderSpec& s : specs) used += (used.empty() ? "" : ", ") + std::string(s.mesh.name);
    colliders_ = std::make_unique<ColliderSet>(specs);
    stepper_ = std::make_unique<Stepper>(*colliders_,
                                         CollisionParams{params_.drag, params_.max_bounces, params_.surface_offset});
    host.info(error_prefix() + std::to_string(specs.size()) + " collider(s)" + (used.empty() ? "" : ": " + used));
    // The host's wind (ABI 1.2; an older host leaves it zero: still air).
    ftn_wind wind{};
    if (info.struct_size >= offsetof(ftn_create_info, wind) + sizeof(ftn_wind)) wind = info.wind;
    const bool drag = params_.drag.linear != 0.0 || params_.drag.quadratic != 0.0;
    if (ftn_wind_any(&wind) && !drag)
        host.warn(error_prefix() + "the scene has wind, but this module's drag is off: wind has no effect on it "
                                   "(set drag.linear or drag.quadratic)");
    windy_ = ftn_wind_any(&wind) && drag;
    if (windy_) ftn_wind_prepare(&wind, info.seed, &wind_);
}

void SprayModule::step(const ftn_step_info& info, sdk::Particles& ps) {
    if (!(info.dt > 0)) throw sdk::Error(error_prefix() + "step needs dt > 0, got " + std::to_string(info.dt));
    StepParams sp;
    sp.dt = info.dt;
    sp.gravity = Vec3(info.gravity[0], info.gravity[1], info.gravity[2]);
    sp.bounds_min = Vec3(info.bounds_min[0], info.bounds_min[1], info.bounds_min[2]);
    sp.bounds_max = Vec3(info.bounds_max[0], info.bounds_max[1], info.bounds_max[2]);
    sp.max_age = params_.max_age;
    sp.time = info.time;
    sp.particles_edited = (sdk::step_flags(info) & FTN_STEP_PARTICLES_EDITED) != 0;
    sp.wind = windy_ ? &wind_ : nullptr;
    if (!(sp.bounds_min.array() <= sp.bounds_max.array()).all())
        throw sdk::Error(error_prefix() + "scene bounds are empty: min " + vec_text(info.bounds_min) + ", max " +
                         vec_text(info.bounds_max));

    ParticleArrays a;
    a.count = ps.size();
    a.position = ps.position();
    a.velocity = ps.velocity();
    a.mass = ps.mass();
    a.position_prev = ps.position_prev();
    a.age = ps.channel<double>(kAgeChannel);
    a.drag_scale = ps.channel<double>(kDragScaleChannel);
    a.breakup_age = ps.channel<double>(kBreakupAgeChannel);
    a.fate = ps.fate();
    a.contact = ps.channel<uint32_t>(kContactChannel);
    // Asleep drops are held at rest under the gravity they fell asleep in
    // (the scene's, constant); any other wakes them.
    if (gravity_ && *gravity_ != sp.gravity)
        for (size_t i = 0; i < a.count; ++i)
            if (a.contact[i] != kNoContact) a.contact[i] &= ~kAsleep;
    gravity_ = sp.gravity;
    tally_ = stepper_->step(sp, a);
    ps.set_fate_count(tally_.fates());
    if (tally_.first_bad != StepTally::none) {
        const size_t i = tally_.first_bad;
        std::ostringstream s;
        s << error_prefix() << "particle id " << ps.id()[i] << " has a non-finite state at t = " << info.time
          << " s: position " << vec_text(a.position + 3 * i) << ", velocity " << vec_text(a.velocity + 3 * i)
          << ", mass " << a.mass[i] << " kg (left unchanged)";
        throw sdk::Error(s.str());
    }
}

void SprayModule::set_contact_cache(bool on) {
    cache_ = on;
    stepper_ = std::make_unique<Stepper>(
        *colliders_, CollisionParams{params_.drag, params_.max_bounces, params_.surface_offset, cache_, keep_contact_});
}

void SprayModule::set_keep_contact(bool on) {
    keep_contact_ = on;
    set_contact_cache(cache_);
}

void SprayModule::insert(const ftn_insert_info& info, sdk::Particles& ps, size_t first, size_t count) {
    const double* x = ps.position();
    const double* v = ps.velocity();
    const double* m = ps.mass();
    for (size_t i = first; i < first + count; ++i) {
        std::string what;
        if (!finite3(x + 3 * i)) what = "a non-finite position " + vec_text(x + 3 * i);
        else if (!finite3(v + 3 * i)) what = "a non-finite velocity " + vec_text(v + 3 * i);
        else if (!std::isfinite(m[i])) what = "a non-finite mass";
        else if (m[i] < 0) what = "a negative mass " + std::to_string(m[i]) + " kg";
        if (!what.empty())
            throw sdk::Error(error_prefix() + "particle id " + std::to_string(ps.id()[i]) + " from " +
                             origin_text(info.origin) + " '" + (info.source ? info.source : "?") + "' has " + what);
    }
    double* age = ps.channel<double>(kAgeChannel);
    for (size_t i = first; i < first + count; ++i) age[i] = 0.0;
}

}  // namespace fountain::spray
