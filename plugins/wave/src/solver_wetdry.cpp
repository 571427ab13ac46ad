// The wet/dry limit of a step: a node that the step took below its ground
// gives exactly the water it held (Solver::limit_outflow).
#include "solver.hpp"

#include <algorithm>
#include <vector>

namespace fountain::wave {

// Wet/dry: a node that the step took below its ground had outflows larger
// than the water it held. Its outflows are scaled by held / outflow, so it
// gives exactly what it had (and keeps its inflows), and the flows
// themselves (the momentum) are scaled alike. Each flow is scaled only by
// its upstream node, so the volume one node gives is the volume the other
// receives. A node that receives less may go below in turn: rounds until
// none does, each node limited at most once (after it, inflows can only
// help). Serial in index order: deterministic, and runs at wet/dry fronts
// only.
void Solver::limit_outflow(double dt) {
    std::fill(negative_.begin(), negative_.end(), 0);
    const size_t nx = grid_.nx, ny = grid_.ny, n = grid_.cells();
    const double cx = dt / grid_.dx, cy = dt / grid_.dy;
    float* QX = qx_.data() + nx;
    float* QY = qy_.data() + nx;
    // The faces of node c: x to the right, x from the left, y above, y below;
    // the depth a face's flow moves per step, positive out of c.
    struct Face {
        float* q;
        double out_per_q;
        size_t other;
    };
    auto faces = [&](size_t c, Face f[4]) {
        size_t k = 0, i = c % nx, j = c / nx;
        if (i + 1 < nx) f[k++] = {QX + c, cx, c + 1};
        if (i > 0) f[k++] = {QX + c - 1, -cx, c - 1};
        if (j + 1 < ny) f[k++] = {QY + c, cy, c + nx};
        if (j > 0) f[k++] = {QY + c - nx, -cy, c - nx};
        return k;
    };
    std::vector<uint8_t> done(n, 0);
    std::vector<size_t> below;
    for (size_t c = 0; c < n; ++c)
        if (m_[c] && h_[c] < b_[c]) below.push_back(c);
    while (!below.empty()) {
        // Every node of the round first, from the flows as they stand (a
        // flow out of one of them is scaled by that node alone).
        std::vector<double> keep(below.size(), 1.0);
        for (size_t k = 0; k < below.size(); ++k) {
            const size_t c = below[k];
            done[c] = 1;
            Face f[4];
            double out = 0;
            for (size_t a = 0, na = faces(c, f); a < na; ++a) out += std::max(*f[a].q * f[a].out_per_q, 0.0);
            const double held = std::max(hp_[c] - b_[c], 0.0);  // before the step
            if (out > held) keep[k] = held / out;
        }
        std::vector<size_t> next;
        for (size_t k = 0; k < below.size(); ++k) {
            if (!(keep[k] < 1)) continue;
            const size_t c = below[k];
            ++limited_;
            Face f[4];
            for (size_t a = 0, na = faces(c, f); a < na; ++a) {
                const double out = *f[a].q * f[a].out_per_q;
                if (!(out > 0)) continue;
                const double back = out - out * keep[k];  // depth not given after all
                h_[c] += back;
                h_[f[a].other] -= back;
                *f[a].q = static_cast<float>(*f[a].q * keep[k]);
                if (!done[f[a].other] && h_[f[a].other] < b_[f[a].other]) next.push_back(f[a].other);
            }
        }
        std::sort(next.begin(), next.end());
        next.erase(std::unique(next.begin(), next.end()), next.end());
        below.erase(below.begin(), below.end());
        for (size_t c : next)
            if (h_[c] < b_[c]) below.push_back(c);
    }
}

}  // namespace fountain::wave
