// Model film, the capillary pressure (docs/physics.md, "Capillary
// pressure"): grad lap h from the texels is exact for a cubic thickness on
// a plane, across triangle edges and up to the mesh's rim; and a sinusoidal
// ripple on a level film without gravity decays at the rate of the linear
// theory of a film pushed by (sigma / rho) grad lap h against Nusselt's drag
// (thin-film lubrication theory: sigma h^3 k^4 / (3 rho nu) where the drag
// dominates).
#include "capillary.hpp"
#include "film_setup.hpp"
#include "geometry/primitives.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <numbers>

using namespace fountain;
using namespace fountain::surface::testing;

TEST(FilmCapillary, PushIsTheGradientOfTheCurvature) {
    // A tilted 0.12 m plane of 288 triangles (1 cm cells, 1.25 mm texels)
    // and a 5 mm kernel; h a cubic in the plane's own axes X, Y.
    const Eigen::Vector3d normal = Eigen::Vector3d(0.3, -0.2, 1).normalized();
    const geometry::Mesh plane = geometry::make_plane(0.12, Eigen::Vector3d(0.01, 0.02, 0.3), normal, 12);
    const surface::FilmMesh mesh(plane.view(), "plane");
    const uint32_t res = 8;
    surface::CapillaryPressure cap(mesh, res, 0.005);
    const Eigen::Vector3d eu = Eigen::Vector3d::UnitZ().cross(normal).normalized(), ev = normal.cross(eu);
    const Eigen::Vector3d o = Eigen::Vector3d(0.01, 0.02, 0.3);
    std::vector<uint32_t> all(mesh.triangle_count());
    for (uint32_t t = 0; t < all.size(); ++t) all[t] = t;
    auto sample = [&](auto&& f) {
        std::vector<double> h(size_t(mesh.triangle_count()) * res * res, 0.0);
        for (uint32_t t = 0; t < mesh.triangle_count(); ++t)
            for (uint32_t b = 0; b < res; ++b)
                for (uint32_t a = 0; a + b < res; ++a) {
                    const Eigen::Vector3d p = mesh.point(t, (a + 0.5) / res, (b + 0.5) / res) - o;
                    h[(t * res + b) * res + a] = f(p.dot(eu), p.dot(ev));
                }
        return h;
    };
    // Texels a kernel and a fit away from the rim (where the average is
    // one-sided), over all of them the worst error relative to `want`.
    auto worst = [&](const Eigen::Vector3d& want, double scale) {
        double w = 0;
        for (uint32_t t = 0; t < mesh.triangle_count(); ++t)
            for (uint32_t b = 0; b < res; ++b)
                for (uint32_t a = 0; a + b < res; ++a) {
                    const Eigen::Vector3d p = mesh.point(t, (a + 0.5) / res, (b + 0.5) / res) - o;
                    if (std::max(std::abs(p.dot(eu)), std::abs(p.dot(ev))) > 0.06 - 0.005 - cap.fit_radius(t)) continue;
                    w = std::max(w, (cap.push((t * res + b) * res + a) - want).norm() / scale);
                }
        return w;
    };
    // A quadratic has a constant curvature: no push at all.
    std::vector<double> quad = sample([](double x, double y) { return 1e-3 + 0.02 * x * x - 0.01 * x * y + 0.03 * y * y; });
    cap.update(quad.data(), all.data(), all.size());
    EXPECT_LT(worst(Eigen::Vector3d::Zero(), 0.1), 1e-4) << "lap h = 0.1 1/m, push 0 (to the stencils' float rounding)";
    // h = 1e-3 + 0.2 X^3 - 0.3 X Y^2 + 0.1 X^2 Y + 0.05 Y^3: lap h = 0.6 X +
    // 0.5 Y, so grad lap h = 0.6 eu + 0.5 ev everywhere (the kernel's average
    // of a linear function is that function, up to the texels' layout).
    std::vector<double> cubic = sample([](double x, double y) {
        return 1e-3 + 0.2 * x * x * x - 0.3 * x * y * y + 0.1 * x * x * y + 0.05 * y * y * y;
    });
    cap.update(cubic.data(), all.data(), all.size());
    const Eigen::Vector3d want = 0.6 * eu + 0.5 * ev;
    EXPECT_LT(worst(want, want.norm()), 0.03);
    std::printf("cubic: worst relative error of the push %.2g\n", worst(want, want.norm()));
    // A level film feels nothing (the stencils act on differences).
    std::vector<double> level(quad.size(), 4e-4);
    cap.update(level.data(), all.data(), all.size());
    EXPECT_EQ(cap.push((5 * res + 2) * res + 3), Eigen::Vector3d::Zero());
}

namespace {

constexpr double kRho = 1000, kSigma = 0.072, kNu = 1e-6;

// A level strip x in [-lx/2, lx/2], y in [-ly/2, ly/2] (z = 0, normal +z)
// of square cells of side `cell`, two triangles each.
geometry::Mesh strip(double lx, double ly, double cell) {
    const int nx = int(std::lround(lx / cell)), ny = int(std::lround(ly / cell));
    std::vector<double> v;
    std::vector<uint32_t> t;
    for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) v.insert(v.end(), {-lx / 2 + i * cell, -ly / 2 + j * cell, 0.0});
    for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
            const uint32_t a = uint32_t(j * (nx + 1) + i), b = a + 1, c = a + uint32_t(nx + 1), d = c + 1;
            t.insert(t.end(), {a, b, d, a, d, c});
        }
    return geometry::build_mesh("strip", v, t);
}

// The ripple's amplitude in the particles' density over the middle
// wavelength |x| < L/2, |y| < 1 cm: 2 <cos(k x)> over the particles there.
double amplitude(Film& film, double k) {
    double sum = 0;
    size_t n = 0;
    for (size_t i = 0; i < film.count(); ++i) {
        const Eigen::Vector3d p = film.position(i);
        if (std::abs(p.x()) >= std::numbers::pi / k || std::abs(p.y()) >= 0.01) continue;
        sum += std::cos(k * p.x()), ++n;
    }
    return 2 * sum / double(n);
}

// The field's mean and the amplitude of cos(k x) in it over the same
// window (least squares of mean + A cos + B sin over the texels).
double field_amplitude(Film& film, double k, double& mean) {
    const surface::FilmMesh& mesh = film.module().mesh();
    const surface::ThicknessField& field = film.module().field();
    const uint32_t res = field.resolution();
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    Eigen::Vector3d r = Eigen::Vector3d::Zero();
    for (uint32_t t = 0; t < mesh.triangle_count(); ++t)
        for (uint32_t b = 0; b < res; ++b)
            for (uint32_t a = 0; a + b < res; ++a) {
                const Eigen::Vector3d p = mesh.point(t, (a + 0.5) / res, (b + 0.5) / res);
                if (std::abs(p.x()) >= std::numbers::pi / k || std::abs(p.y()) >= 0.01) continue;
                const Eigen::Vector3d phi(1, std::cos(k * p.x()), std::sin(k * p.x()));
                m += phi * phi.transpose();
                r += phi * field.at((t * res + b) * res + a);
            }
    const Eigen::Vector3d c = m.ldlt().solve(r);
    mean = c(0);
    return c(1);
}

}  // namespace

TEST(FilmCapillary, RippleDecaysAtTheLinearTheorysRate) {
    // A level strip 12 x 6 cm (5 mm cells, 0.625 mm texels), no gravity, no
    // adhesion: only the capillary pressure and the drag act. The film,
    // 0.3 mm thick, carries a ripple of wavelength L = 3 cm and 10%
    // amplitude: particles of equal mass on a lattice of 0.5 mm, their
    // density 1 + 0.1 cos(k x) (x from the inverse of x + 0.1 sin(k x) / k).
    // The strip's open rims disturb the film near them (the field is
    // one-sided there); the middle wavelength, measured, is 4.5 cm from the
    // ends and 2 cm from the sides.
    const double L = 0.03, k = 2 * std::numbers::pi / L, h0 = 3e-4, ripple = 0.1, spacing = 5e-4, dt = 1.0 / 480;
    const double lx = 0.12, ly = 0.06, eps = 0.003;
    FilmSetup host;
    host.set("model", "film");
    host.set("adhesion", 0.0);
    host.set("surface_tension", kSigma);
    host.set("capillary_pressure", true);
    host.set("viscosity", kNu);
    host.set("kernel_radius", eps);
    host.add_geometry("strip", strip(lx, ly, 0.005));
    Film film(host, dt, Eigen::Vector3d::Zero());
    const double mass = kRho * h0 * spacing * spacing;
    std::vector<Eigen::Vector3d> x, v;
    std::vector<double> m;
    const int nx = int(std::lround(lx / spacing)), ny = int(std::lround(ly / spacing));
    for (int i = 0; i < nx; ++i) {
        const double target = -lx / 2 + (i + 0.5) * spacing;
        double px = target;  // Newton on px + ripple sin(k px) / k = target
        for (int it = 0; it < 20; ++it)
            px -= (px + ripple * std::sin(k * px) / k - target) / (1 + ripple * std::cos(k * px));
        for (int j = 0; j < ny; ++j) {
            x.emplace_back(px, -ly / 2 + (j + 0.5) * spacing, 0);
            v.emplace_back(Eigen::Vector3d::Zero());
            m.push_back(mass);
        }
    }
    film.emit(x, v, m);

    // The first step builds the field of the particles as placed.
    film.step();
    double mean = 0;
    const double filter = field_amplitude(film, k, mean) / (ripple * mean);
    const double own =
        mass / kRho * film.module().field().self_weight(film.module().wet_map().texel(film.triangle(0), film.u(0), film.v(0)));
    // Measured from t1 (the fast root, gamma, long gone) to t2.
    const double t1 = 0.05, t2 = 0.3;
    double a1 = 0, a2 = 0;
    for (int s = 1; s * dt < t2 + 0.5 * dt; ++s) {
        if (std::abs(s * dt - t1) < 0.5 * dt) a1 = amplitude(film, k);
        film.step();
    }
    a2 = amplitude(film, k);
    ASSERT_EQ(film.left().size(), 0u);
    ASSERT_GT(a2, 0);
    const double measured = std::log(a1 / a2) / (t2 - t1);
    // Linear theory of the step's laws: eta'' + gamma eta' + omega^2 eta = 0
    // with the drag gamma = 3 nu / h^2 (h the film around a particle: the
    // field less its own share) and omega^2 = sigma h0 k^4 / rho times the
    // kernel's transform twice, W(k)^2 (the field shows the particles'
    // ripple by W(k), measured as the field's amplitude over the
    // particles'; the push is averaged over the kernel once more); the
    // ripple lives on in the slow root. Lubrication theory is its limit
    // sigma h^3 k^4 / (3 rho nu) for strong drag.
    const double gamma = 3 * kNu / ((mean - own) * (mean - own));
    const double omega2 = kSigma * mean * std::pow(k, 4) / kRho * filter * filter;
    const double slow = gamma / 2 - std::sqrt(gamma * gamma / 4 - omega2);
    const double lubrication = kSigma * std::pow(mean, 3) * std::pow(k, 4) / (3 * kRho * kNu);
    std::printf("h0 %.4g mm, kernel's transform %.4f, own share %.4f: decay rate measured %.4f 1/s, linear theory "
                "%.4f (lubrication, no kernel %.4f)\n",
                mean * 1e3, filter, own / mean, measured, slow, lubrication);
    EXPECT_NEAR(mean, h0, 0.02 * h0);
    EXPECT_NEAR(measured, slow, 0.1 * slow);
}
