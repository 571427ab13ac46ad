// The surface particles' step: per particle the adhesion test, the
// velocity update (the report's friction, roughness and wetness, or the
// film model's laws from the thickness field), the walk, the fate and the
// wet map marks, over a block of the host's arrays (docs/surface.md,
// docs/physics.md).
#pragma once

#include "capillary.hpp"
#include "film_velocity.hpp"
#include "edge_walk.hpp"
#include "film_params.hpp"
#include "gradient_noise.hpp"
#include "mesh_search.hpp"
#include "thickness_field.hpp"
#include "wet_map.hpp"

namespace fountain::surface {

struct StepConstants {
    const FilmMesh* mesh = nullptr;
    const MeshSearch* search = nullptr;  // places particles that insert() did not
    const FilmParams* params = nullptr;
    const GradientNoise* noise = nullptr;
    WetMap* wet = nullptr;  // the trail is read; the visible map is set (all writers store 1)
    const ThicknessField* field = nullptr;  // model film: built before the pass, read-only in it
    const CapillaryPressure* capillary = nullptr;  // model film with surface_tension > 0: updated before the pass
    const FilmVelocity* film_velocity = nullptr;   // model film with film_separation: updated before the pass
    bool film = false;                      // model film (else the report's laws)
    Vec3 gravity = Vec3::Zero();
    double dt = 0;
    double sharp_cos = 0;
    double inv_roughness_scale = 0;  // 1 / roughness.scale (a product in the hot loop, not a division)
    Vec3 bounds_min = Vec3::Zero(), bounds_max = Vec3::Zero();
    uint32_t port = 0;  // fate of a leaving particle: FTN_FATE_PORT(port)
};

// The host's particle arrays of one step (struct of arrays; id may be null),
// plus, for a flow-based trail only, the module's scratch: per particle the
// trail texel it left (FTN_NONE if none). A binary trail is marked in the
// pass instead (trail null).
struct FilmArrays {
    double* position = nullptr;
    double* velocity = nullptr;
    double* position_prev = nullptr;
    const double* mass = nullptr;
    const uint64_t* id = nullptr;
    uint32_t* fate = nullptr;
    uint32_t* triangle = nullptr;
    double* uv = nullptr;
    uint32_t* trail = nullptr;
    double* thickness = nullptr;  // channel: h (m) at the particle after its move (0: report model); may be null
};

// Steps particles [begin, end): moves them, writes position_prev, position,
// velocity, triangle and uv, sets fates (detach port, or culled outside the
// bounds), the visible wet map and the trail marks or scratch. Returns the number of
// fates set. Throws sdk::Error for a mass that is not positive.
size_t step_particles(const StepConstants& c, const FilmArrays& a, size_t begin, size_t end);

// A particle at the nearest surface point to p, with velocity vel made tangential.
FilmState snap(const MeshSearch& search, const FilmMesh& mesh, const Vec3& p, const Vec3& vel);

}  // namespace fountain::surface
