#include "film_module.hpp"

#include <fountain/ext/film.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <utility>

namespace fountain::surface {

namespace {

constexpr size_t kBlock = 2048;  // particles per TBB task; results do not depend on it

// Counts, in parallel, the indices in [0, n) for which body(i) returns true.
// Integer sums are exact, so the count does not depend on the split.
template <class F>
size_t parallel_count(size_t n, F&& body) {
    return tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, kBlock), size_t(0),
        [&](const tbb::blocked_range<size_t>& r, size_t acc) {
            for (size_t i = r.begin(); i != r.end(); ++i) acc += body(i) ? 1 : 0;
            return acc;
        },
        std::plus<size_t>());
}

Vec3 load(const double* a, size_t i) { return Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]); }
void store(double* a, size_t i, const Vec3& v) {
    a[3 * i] = v.x(), a[3 * i + 1] = v.y(), a[3 * i + 2] = v.z();
}

// Copies a capability's record into the caller's, as much of it as the
// caller's struct_size says it knows (0: all), and says how much.
ftn_status get_wetmap(void* instance, ftn_wetmap* out) {
    if (!instance || !out) return FTN_INVALID_ARGUMENT;
    const FilmModule& m = *static_cast<const FilmModule*>(instance);
    ftn_wetmap w{};
    w.struct_size = sizeof w;
    w.geometry = m.mesh().name().c_str();
    w.triangle_count = m.wet_map().triangle_count();
    w.resolution = m.wet_map().resolution();
    w.texels = m.wet_map().texels().data();
    return sdk::hand_out(w, out);
}

const ftn_wetmap_api kWetmapApi = {sizeof(ftn_wetmap_api), &get_wetmap};

ftn_status get_film(void* instance, ftn_film_field* out) {
    if (!instance || !out) return FTN_INVALID_ARGUMENT;
    const FilmModule& m = *static_cast<const FilmModule*>(instance);
    ftn_film_field f{};
    f.struct_size = sizeof f;
    f.geometry = m.mesh().name().c_str();
    f.triangle_count = m.field().triangle_count();
    f.resolution = m.field().resolution();
    f.thickness = m.field().thickness().data();
    // Null after a step the host said nobody reads (FTN_STEP_UNREAD): its
    // build summed no momenta.
    f.velocity = m.field().velocity_known() ? m.field().velocity().data() : nullptr;
    f.density = m.field().density();
    return sdk::hand_out(f, out);
}

const ftn_film_api kFilmApi = {sizeof(ftn_film_api), &get_film};

}  // namespace

sdk::ModuleInfo FilmModule::info() {
    sdk::ModuleInfo m;
    m.id = "org.fountain.surface";
    m.type = "surface";
    m.version = {1, 0, 0};
    m.doc = "Thin water film on a welded triangle mesh: a thickness field, a film's motion laws (Nusselt drag, film "
            "pressure, adhesion per unit area) or the report's (friction, adhesion per particle), roughness, "
            "convex-edge fly-off and a wet/dry map.";
    m.kind = FTN_MODULE_PARTICLES;
    m.flags = FTN_MODULE_WRITES_PREV;
    m.params = schema();
    m.channels = {
        {"triangle", FTN_U32, 1, double(FTN_NONE), "Index of the triangle the particle is on."},
        {"uv", FTN_F64, 2, 0.0, "Barycentric (u, v) in that triangle: P = A + u (B - A) + v (C - A)."},
        {"thickness", FTN_F64, 1, 0.0, "Film thickness h (m) of the thickness field at the particle."},
    };
    m.ports = {
        {"detach", FTN_PORT_EXIT, FTN_CAP_DROPS,
         "Particles that lose adhesion, fly off a convex edge or fall off an open edge (position, velocity, mass)."},
        {"impact", FTN_PORT_ENTRY, FTN_CAP_DROPS,
         "Claims particles whose step segment crosses the mesh from its outer side; they land on the hit point "
         "with a tangential velocity."},
    };
    m.capabilities = {FTN_CAP_WETMAP, FTN_CAP_FILM};
    return m;
}

FilmModule::FilmModule(const sdk::Host& host, const ftn_create_info& info) : params_(read(host)) {
    ftn_mesh m{};
    m.struct_size = sizeof m;
    if (host.raw()->geometry(host.raw()->ctx, params_.geometry.c_str(), &m) != FTN_OK) {
        std::string loc = host.where("geometry");
        throw sdk::Error((loc.empty() ? "" : loc + ": ") + "surface '" + (info.instance_name ? info.instance_name : "") +
                         "': unknown geometry '" + params_.geometry + "'");
    }
    mesh_ = std::make_unique<FilmMesh>(m, params_.geometry);
    search_ = std::make_unique<MeshSearch>(*mesh_);
    noise_ = std::make_unique<GradientNoise>(info.seed);
    std::vector<double> areas(mesh_->triangle_count());
    for (uint32_t t = 0; t < mesh_->triangle_count(); ++t)
        areas[t] = 0.5 * mesh_->tri(t).e1.cross(mesh_->tri(t).e2).norm();
    const bool report = params_.model == FilmModel::Report;  // the film model has no friction trail
    wet_ = std::make_unique<WetMap>(mesh_->triangle_count(), params_.wet_resolution, params_.drying_rate,
                                    params_.wet_friction_factor, report ? params_.saturation_flow : 0.0, areas);
    // Only the film model has a thickness field (the report's laws do not
    // need one, and its stencils cost memory on fine meshes).
    if (!report)
        field_ = std::make_unique<ThicknessField>(*mesh_, params_.wet_resolution, params_.kernel_radius, params_.density);
    if (!report && params_.capillary_pressure)
        capillary_ = std::make_unique<CapillaryPressure>(*mesh_, params_.wet_resolution, params_.kernel_radius);
    if (!report && params_.film_separation)
        film_velocity_ = std::make_unique<FilmVelocity>(*mesh_, params_.kernel_radius);
    sharp_cos_ = std::cos(params_.sharp_edge_angle_deg * std::numbers::pi / 180.0);
    for (const sdk::Channel& ch : FilmModule::info().channels)
        extra_strides_.push_back(ch.components * ftn_scalar_size(ch.scalar));
}

StepConstants FilmModule::constants(const double gravity[3], double dt) const {
    StepConstants c;
    c.mesh = mesh_.get();
    c.search = search_.get();
    c.params = &params_;
    c.noise = noise_.get();
    c.wet = wet_.get();
    c.field = field_.get();
    c.film = params_.model == FilmModel::Film;
    c.gravity = Vec3(gravity[0], gravity[1], gravity[2]);
    if (field_) mesh_->use_gravity(c.gravity);
    c.capillary = capillary_.get();
    c.film_velocity = film_velocity_.get();
    c.dt = dt;
    c.sharp_cos = sharp_cos_;
    c.inv_roughness_scale = 1.0 / params_.roughness_scale;
    c.port = kDetachPort;
    return c;
}

void FilmModule::restore_order(sdk::Particles& ps) {
    const size_t n = ps.size();
    const uint32_t* tri = ps.channel<uint32_t>(kTriangleChannel);
    const double* uv = ps.channel<double>(kUvChannel);
    const uint32_t res = wet_->resolution();
    // The texel index while it fits the keys' 32 bits, else the triangle.
    const bool texels = uint64_t(mesh_->triangle_count()) * res * res < FTN_NONE;
    std::vector<uint32_t> keys(n);
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, kBlock), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i != r.end(); ++i)
            keys[i] = !texels || tri[i] == FTN_NONE ? tri[i] : texel_index(res, tri[i], uv[2 * i], uv[2 * i + 1]);
    });
    const std::vector<uint32_t> perm = stable_order(keys);
    keys = {};  // its memory back before the scratch's
    permute_particles(*ps.raw(), extra_strides_, perm.data());
    ++sorts_;
}

void FilmModule::step(const ftn_step_info& info, sdk::Particles& ps) {
    const size_t n = ps.size();
    // Before anything reads the particles or sets a fate (plugin.h: a
    // module may permute its particles there).
    if (params_.spatial_order && n <= FTN_NONE && order_.due(order_breaks(ps.channel<uint32_t>(kTriangleChannel), n)))
        restore_order(ps);
    wet_->dry(info.dt);
    const bool flow_trail = !wet_->binary_trail();
    if (flow_trail) trail_texels_.resize(n);  // every entry is written below
    // The field from where the particles are now: read by the film laws of
    // this step and exported until the next. The deposit's momenta are for
    // velocity sharing and for whoever reads the film's velocity after the
    // step: left out of a step that the host says nobody reads, where the
    // laws do not share velocities.
    const bool unread = (sdk::step_flags(info) & FTN_STEP_UNREAD) != 0;
    if (field_)
        field_->build(ps.channel<uint32_t>(kTriangleChannel), ps.channel<double>(kUvChannel), ps.mass(),
                      unread && !params_.velocity_sharing ? nullptr : ps.velocity(), n);
    if (capillary_) capillary_->update(field_->thickness().data(), ps.channel<uint32_t>(kTriangleChannel), n);
    if (film_velocity_)
        film_velocity_->update(ps.channel<uint32_t>(kTriangleChannel), ps.mass(), ps.velocity(), n);
    if (n == 0) {
        ps.set_fate_count(0);
        return;
    }
    StepConstants c = constants(info.gravity, info.dt);
    for (int k = 0; k < 3; ++k) c.bounds_min[k] = info.bounds_min[k], c.bounds_max[k] = info.bounds_max[k];
    FilmArrays a;
    a.position = ps.position();
    a.velocity = ps.velocity();
    a.position_prev = ps.position_prev();
    a.mass = ps.mass();
    a.id = ps.id();
    a.fate = ps.fate();
    a.triangle = ps.channel<uint32_t>(kTriangleChannel);
    a.uv = ps.channel<double>(kUvChannel);
    a.trail = flow_trail ? trail_texels_.data() : nullptr;
    a.thickness = ps.channel<double>(kThicknessChannel);

    // The fates are counted in the same pass (integer sums: exact for any split).
    const size_t leaving = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, n, kBlock), size_t(0),
        [&](const tbb::blocked_range<size_t>& r, size_t left) { return left + step_particles(c, a, r.begin(), r.end()); },
        std::plus<size_t>());
    if (flow_trail) wet_->wet({}, trail_texels_, a.mass);
    ps.set_fate_count(leaving);
}

void FilmModule::insert(const ftn_insert_info& info, sdk::Particles& ps, size_t first, size_t count) {
    double* pos = ps.position();
    double* vel = ps.velocity();
    double* prev = ps.position_prev();
    uint32_t* tri = ps.channel<uint32_t>(kTriangleChannel);
    double* uv = ps.channel<double>(kUvChannel);
    const uint32_t ntri = mesh_->triangle_count();
    const bool tagged = info.origin == FTN_INSERT_TRANSFER && info.tags;
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, kBlock), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t j = r.begin(); j != r.end(); ++j) {
            size_t i = first + j;
            Vec3 p = load(pos, i);
            FilmState s{FTN_NONE, 0, 0, load(vel, i)};
            uint32_t tag = tagged ? info.tags[j] : 0;
            if (tag >= 1 && tag - 1 < ntri) {  // our own claim: the hit triangle
                s.tri = tag - 1;
                mesh_->uv_of(s.tri, p, s.u, s.v);
                clamp_uv(s.u, s.v);
                const Vec3& nrm = mesh_->tri(s.tri).n;
                s.vel -= s.vel.dot(nrm) * nrm;
            } else {
                s = snap(*search_, *mesh_, p, s.vel);
            }
            Vec3 q = mesh_->point(s.tri, s.u, s.v);
            store(pos, i, q);
            if (prev) store(prev, i, q);
            store(vel, i, s.vel);
            tri[i] = s.tri;
            uv[2 * i] = s.u;
            uv[2 * i + 1] = s.v;
        }
    });
}

size_t FilmModule::claim(const ftn_claim_info&, sdk::Particles& ps, uint32_t* claims) {
    double* pos = ps.position();
    double* vel = ps.velocity();
    const double* prev = ps.position_prev();
    const double keep = 1.0 - params_.impact_normal_loss;
    return parallel_count(ps.size(), [&](size_t i) {
        Vec3 from = load(prev, i), to = load(pos, i);
        SurfacePoint hit;
        if (!(from != to) || !search_->first_hit(from, to, kMinImpactHeight, hit)) return false;
        const Vec3& nrm = mesh_->tri(hit.triangle).n;
        Vec3 v = load(vel, i);
        double vn = v.dot(nrm);
        Vec3 vt = v - vn * nrm;
        // What the impact keeps of the normal speed goes on along the surface.
        double vt_len = vt.norm();
        if (keep > 0 && vt_len > 0) vt *= (vt_len + keep * std::abs(vn)) / vt_len;
        store(pos, i, mesh_->point(hit.triangle, hit.u, hit.v));
        store(vel, i, vt);
        claims[i] = hit.triangle + 1;
        return true;
    });
}

const void* FilmModule::capability(const char* id) {
    if (id && std::strcmp(id, FTN_CAP_WETMAP) == 0) return &kWetmapApi;
    if (id && std::strcmp(id, FTN_CAP_FILM) == 0) return field_ ? &kFilmApi : nullptr;
    return nullptr;
}

void FilmModule::save_state(sdk::StateWriter& w) const {
    w.array(wet_->texels().data(), wet_->texels().size());
    w.array(wet_->trail().data(), wet_->trail().size());
    if (params_.spatial_order) {  // only then: other scenes' states keep their bytes
        const std::vector<double> order = order_.saved();
        w.array(order.data(), order.size());
    }
}

void FilmModule::load_state(sdk::StateReader& r) {
    r.array(wet_->texels().data(), wet_->texels().size(), "the wet map");
    r.array(wet_->trail().data(), wet_->trail().size(), "the wet map's trail");
    if (params_.spatial_order) {
        std::vector<double> order = order_.saved();
        r.array(order.data(), order.size(), "the spatial order's count");
        order_.restore(order);
    }
    wet_->refresh_live();
}

}  // namespace fountain::surface
