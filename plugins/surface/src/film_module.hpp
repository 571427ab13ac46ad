// The film module ("org.fountain.surface", scene type "surface") as a
// class for module.hpp. State per particle is (triangle, uv) plus the
// velocity; the position is derived from them every step.
#pragma once

#include "film_params.hpp"
#include "film_step.hpp"
#include "mesh_search.hpp"
#include "spatial_order.hpp"

#include <fountain/module.hpp>

#include <memory>
#include <vector>

namespace fountain::surface {

class FilmModule {
public:
    // Channel and port indices of the descriptor.
    static constexpr uint32_t kTriangleChannel = 0, kUvChannel = 1, kThicknessChannel = 2;
    static constexpr uint32_t kDetachPort = 0, kImpactPort = 1;
    // A spray start closer than this to a plane is not "outside" it (m).
    static constexpr double kMinImpactHeight = 1e-9;

    static sdk::ModuleInfo info();
    FilmModule(const sdk::Host& host, const ftn_create_info& info);

    void step(const ftn_step_info& info, sdk::Particles& ps);
    void insert(const ftn_insert_info& info, sdk::Particles& ps, size_t first, size_t count);
    size_t claim(const ftn_claim_info& info, sdk::Particles& ps, uint32_t* claims);
    const void* capability(const char* id);
    // Restarts: the wet map (visible layer and trail, marks included); the
    // particles are the host's, the rest comes from the scene.
    void save_state(sdk::StateWriter& w) const;
    void load_state(sdk::StateReader& r);

    const FilmMesh& mesh() const { return *mesh_; }
    const WetMap& wet_map() const { return *wet_; }
    WetMap& wet_map() { return *wet_; }
    // The film model's thickness field (the report model has none).
    const ThicknessField& field() const { return *field_; }
    const FilmParams& params() const { return params_; }
    // How many times spatial_order has sorted the particles.
    size_t sorts() const { return sorts_; }

private:
    StepConstants constants(const double gravity[3], double dt) const;
    // Sorts the particles by texel (spatial_order.hpp), every channel alike.
    void restore_order(sdk::Particles& ps);

    FilmParams params_;
    std::unique_ptr<FilmMesh> mesh_;
    std::unique_ptr<MeshSearch> search_;
    std::unique_ptr<GradientNoise> noise_;
    std::unique_ptr<WetMap> wet_;
    std::unique_ptr<ThicknessField> field_;  // model film only
    std::unique_ptr<CapillaryPressure> capillary_;  // model film with surface_tension > 0 only
    std::unique_ptr<FilmVelocity> film_velocity_;  // model film with film_separation only
    std::vector<uint32_t> trail_texels_;  // per particle, scratch of step() (flow-based trail only)
    double sharp_cos_ = 0;
    SpatialOrder order_;                 // spatial_order: when to sort
    size_t sorts_ = 0;
    std::vector<size_t> extra_strides_;  // bytes per particle of each extra channel
};

}  // namespace fountain::surface
