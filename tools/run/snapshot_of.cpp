#include "run/snapshot_of.hpp"

#include "run/frame_writer.hpp"

#include <cstddef>

namespace fountain {

namespace {

// The SDK capabilities tools read; a module answers a capability when its
// get_capability gives a table for the id.
constexpr const char* kToolCapabilities[] = {FTN_CAP_WETMAP, FTN_CAP_FILM, FTN_CAP_HEIGHTFIELD, FTN_CAP_DROPS};

std::vector<std::string> capabilities_of(const Module& m) {
    std::vector<std::string> ids;
    for (const char* id : kToolCapabilities)
        if (m.capability(id)) ids.push_back(id);
    return ids;
}

// The scene mesh a capability's table names, or nullptr.
const geometry::Mesh* mesh_named(const Simulation& sim, const char* name) {
    const geometry::Mesh* mesh = nullptr;
    for (const auto& g : sim.geometry())
        if (name && g->name == name) mesh = g.get();
    return mesh;
}

}  // namespace

output::Snapshot snapshot_of(const Simulation& sim, bool films) {
    output::Snapshot snap;
    snap.frame = sim.frame();
    snap.time = sim.time();
    for (const auto& m : sim.geometry()) snap.meshes.push_back(m.get());
    for (Module* m : sim.modules()) {
        if (const ParticleStore* s = m->particles()) {
            output::ParticleSet set;
            set.module = m->name();
            set.type = m->type();
            set.capabilities = capabilities_of(*m);
            // Drops are drawn with the density their table gives.
            if (auto* drops = static_cast<const ftn_drops_api*>(m->capability(FTN_CAP_DROPS)))
                if (drops->struct_size >= offsetof(ftn_drops_api, density) + sizeof drops->density)
                    set.density = drops->density;
            set.count = s->size();
            set.position = s->position();
            set.velocity = s->velocity();
            set.mass = s->mass();
            set.id = s->id();
            snap.particles.push_back(set);
        }
        if (auto* hf = static_cast<const ftn_heightfield_api*>(m->capability(FTN_CAP_HEIGHTFIELD))) {
            output::FieldView f;
            f.module = m->name();
            f.grid.struct_size = sizeof f.grid;
            if (hf->get && hf->get(m->instance(), &f.grid) == FTN_OK) snap.fields.push_back(f);
        }
        if (auto* wm = static_cast<const ftn_wetmap_api*>(m->capability(FTN_CAP_WETMAP))) {
            output::WetmapView w;
            w.module = m->name();
            w.map.struct_size = sizeof w.map;
            if (wm->get && wm->get(m->instance(), &w.map) == FTN_OK && (w.mesh = mesh_named(sim, w.map.geometry)))
                snap.wetmaps.push_back(w);
        }
        if (auto* fm = static_cast<const ftn_film_api*>(m->capability(FTN_CAP_FILM)); fm && films) {
            output::FilmView v;
            v.module = m->name();
            v.field.struct_size = sizeof v.field;
            if (fm->get && fm->get(m->instance(), &v.field) == FTN_OK && (v.mesh = mesh_named(sim, v.field.geometry)))
                snap.films.push_back(v);
        }
    }
    return snap;
}

output::RunInfo run_info_of(const Simulation& sim, int last_frame) {
    output::RunInfo run;
    run.frame_rate = sim.frame_rate();
    run.dt = sim.dt();
    run.first_frame = sim.frame();
    run.last_frame = last_frame;
    // The manifest lists the capabilities the tools read (docs/outputs.md).
    for (Module* m : sim.modules()) {
        output::ModuleInfo info{m->name(), m->type(), capabilities_of(*m), {}, {}};
        if (auto* wm = static_cast<const ftn_wetmap_api*>(m->capability(FTN_CAP_WETMAP))) {
            ftn_wetmap map{};
            map.struct_size = sizeof map;
            if (wm->get && wm->get(m->instance(), &map) == FTN_OK && map.geometry) info.geometry = map.geometry;
        }
        if (auto* fm = static_cast<const ftn_film_api*>(m->capability(FTN_CAP_FILM))) {
            ftn_film_field field{};
            field.struct_size = sizeof field;
            if (fm->get && fm->get(m->instance(), &field) == FTN_OK) {
                if (field.geometry) info.geometry = field.geometry;
                info.density = field.density;
            }
        }
        run.modules.push_back(std::move(info));
    }
    return run;
}

OutputSupport build_output_support() {
    return {output::build_has_preview(), output::build_has_openvdb()};
}

void check_output_support(const Simulation& sim, OutputSupport support) {
    OutputSettings s = effective_output(sim, support);
    auto refuse = [](const SceneLocation& l, const std::string& message) {
        throw SceneError(l.file, l.line, l.column, message);
    };
    if (s.preview.enabled && !support.preview)
        refuse(s.preview.where, "output.preview: this build of Fountain has no preview renderer (built without "
                                "OSMesa or with FOUNTAIN_WITH_PREVIEW=OFF); write 'preview: false'");
    if (s.spray_vdb.enabled && !support.openvdb)
        refuse(s.spray_vdb.where, "output.spray_vdb: this build of Fountain has no OpenVDB (built with "
                                  "FOUNTAIN_WITH_OPENVDB=OFF); remove spray_vdb or write 'spray_vdb: false'");
}

OutputSettings effective_output(const Simulation& sim, OutputSupport support) {
    OutputSettings s = sim.output();
    if (!s.preview.requested && !support.preview) s.preview.enabled = false;
    return s;
}

}  // namespace fountain
