"""numpy reference of the wave plugin's Kass-Miller step (same method:
e from d = max(h - b, 0) with the walled / upstream-dry face rule, rows
then columns, Thomas algorithm vectorised over all lines of a sweep).

    python numpy_wave.py --n 1024 --dtype float32 --steps 5
prints ms of CPU time per step. Also importable: step(h, hp, b, mask, kx, ky, tau)."""
import argparse
import time

import numpy as np


def faces(h, d, m, k, axis):
    """e across the faces between neighbours along `axis` (shape n-1 there)."""
    sl_a = [slice(None)] * 2
    sl_b = [slice(None)] * 2
    sl_a[axis] = slice(0, -1)
    sl_b[axis] = slice(1, None)
    ha, hb, da, db = h[tuple(sl_a)], h[tuple(sl_b)], d[tuple(sl_a)], d[tuple(sl_b)]
    up = np.where(ha > hb, da, np.where(hb > ha, db, np.maximum(da, db)))
    open_ = (m[tuple(sl_a)] & m[tuple(sl_b)]).astype(bool) & (up > 0)
    return np.where(open_, k * (da + db), 0).astype(h.dtype)


def thomas_rows(e, rhs):
    """Solve -e_l x_{i-1} + (1 + e_l + e_r) x_i - e_r x_{i+1} = rhs along axis 1
    for all rows at once; e has shape (ny, nx - 1)."""
    ny, nx = rhs.shape
    q = np.empty_like(rhs)
    dp = np.empty_like(rhs)
    zero = np.zeros(ny, dtype=rhs.dtype)
    el, qp, dpp = zero, zero, zero
    for i in range(nx):
        er = e[:, i] if i < nx - 1 else zero
        m = 1 / (1 + el + er - el * qp)
        qp = er * m
        dpp = (rhs[:, i] + el * dpp) * m
        q[:, i] = qp
        dp[:, i] = dpp
        el = er
    x = np.empty_like(rhs)
    xn = zero
    for i in range(nx - 1, -1, -1):
        xn = dp[:, i] + q[:, i] * xn
        x[:, i] = xn
    return x


def step(h, hp, b, mask, kx, ky, tau):
    """One step; returns (h_new, h) as the new (current, previous)."""
    d = np.where(mask, np.maximum(h - b, 0), 0).astype(h.dtype)
    rhs = h + (1 - tau) * (h - hp)
    hs = thomas_rows(faces(h, d, mask, kx, 1), rhs)
    # Columns: the same solver on the transposed views (rows of the transpose).
    hn = thomas_rows(faces(h, d, mask, ky, 0).T, hs.T).T
    return np.ascontiguousarray(hn), h


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--n", type=int, default=1024)
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--dtype", default="float64", choices=["float32", "float64"])
    a = ap.parse_args()
    dt_ = np.dtype(a.dtype)
    n = a.n
    dx = 4.0 / (n - 1)
    depth = 0.5
    dt = 0.5 * dx / np.sqrt(9.81 * depth)
    x = -2 + dx * np.arange(n)
    X, Y = np.meshgrid(x, x)
    h = (depth + 0.01 * np.exp(-(X**2 + Y**2) / (2 * 0.05**2))).astype(dt_)
    hp = h.copy()
    b = np.zeros_like(h)
    mask = np.ones((n, n), dtype=np.uint8)
    k = dt_.type(9.81 * dt * dt / (2 * dx * dx))
    h, hp = step(h, hp, b, mask, k, k, 0.0)  # warm up
    best = float("inf")
    for _ in range(a.steps):
        t0 = time.process_time()  # CPU time: other load on the machine does not count
        h, hp = step(h, hp, b, mask, k, k, 0.0)
        best = min(best, time.process_time() - t0)
    print(f"numpy {a.dtype} n={n}: {best * 1e3:.1f} ms per step (CPU time, best of {a.steps})")


if __name__ == "__main__":
    main()
