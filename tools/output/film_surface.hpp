// The film layer as a closed mesh: the water a film module holds
// (fountain.film/1) as a thin shell over the wet part of its mesh.
//
// Each triangle is split into res x res sub-triangles on the wet-map texel
// lattice (texel (a, b) covers the cell's upright sub-triangle and, inside
// the triangle, the inverted one), so a rivulet one texel wide gives a
// layer one texel wide. Lattice points on shared edges and corners are
// welded, so the top is one smooth surface across triangle edges.
//
// A lattice point's thickness is the area-weighted mean over its wet
// sub-triangles: then sum(vertex area / 3 * h) equals sum(texel area * h),
// so the layer holds the field's volume (up to the bending of the normal
// on curved stone). The top is lifted along the vertex-averaged normal, by
// h / cos(angle to the faces) so the thickness across each face stays h.
// The bottom lies on the stone; side walls close the shell where wet
// meets dry. Where wet sub-triangles touch only at a corner the point is
// split, so every edge is shared by exactly two faces.
#pragma once

#include "output/snapshot.hpp"

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fountain::output {

struct FilmLayer {
    std::vector<float> points;        // 3 per vertex (top vertices, then bottom)
    std::vector<float> velocity;      // 3 per vertex, m/s
    std::vector<float> thickness;     // 1 per vertex, m
    std::vector<uint32_t> triangles;  // 3 per face, counter-clockwise seen from outside
    double water_volume = 0;          // m^3 of the field: sum(texel area * thickness)
    double visual_volume = 0;         // m^3 added by min_thickness (0 when it is off)
};

// Builds layers; keeps the texel lattice of each mesh between frames.
class FilmSurfacer {
public:
    FilmSurfacer();
    ~FilmSurfacer();
    FilmSurfacer(const FilmSurfacer&) = delete;
    FilmSurfacer& operator=(const FilmSurfacer&) = delete;

    // OutputError (naming the module) for a field that does not match its
    // mesh, or a negative or non-finite thickness. Wet texels thinner than
    // min_thickness (m, 0: off) are drawn that thick; the water added so is
    // visual_volume.
    FilmLayer build(const FilmView& film, double min_thickness = 0);

private:
    struct Lattice;
    std::vector<std::unique_ptr<Lattice>> cache_;
};

// The layer as binary PLY: float x y z, thickness, vx vy vz per vertex;
// header comments give the module, the water volume and the visual volume.
void write_film_ply(const std::filesystem::path& path, const std::string& module, const FilmLayer& layer);

// The area of texel `texel` of `triangle_area` at resolution res: the part
// of its cell inside the triangle (2 A / res^2, A / res^2 on the diagonal).
double texel_area(double triangle_area, uint32_t res, uint32_t a, uint32_t b);

}  // namespace fountain::output
