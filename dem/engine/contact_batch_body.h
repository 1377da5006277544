// The body of evaluate_contact_batch for one lane width, included by
// contact_batch_lanes2.cc and contact_batch_lanes4.cc only. Everything here
// has internal linkage: the 4-lane file is compiled with -mavx2, and no
// function compiled that way may be shared with the rest of the program,
// which also runs where AVX2 is missing.
//
// Each line mirrors an operation of contact_kernel() in simulation.cc, in
// its order (including the 0 + a*b that starts every dot product there), so
// that the lanes round exactly as the scalar kernel does.
#include "dem/engine/contact_batch.h"

#ifndef COSSERAT_BATCH_LANES
#error "define COSSERAT_BATCH_LANES (2 or 4) before including contact_batch_body.h"
#endif

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace
{
constexpr int lanes = COSSERAT_BATCH_LANES;
using vd = double __attribute__((vector_size(8 * lanes)));
using vm = long long __attribute__((vector_size(8 * lanes)));

inline vd load(const double* p)
{
  vd r;
  __builtin_memcpy(&r, p, sizeof r);
  return r;
}
inline void store(double* p, vd a)
{
  __builtin_memcpy(p, &a, sizeof a);
}
inline vd splat(double x)
{
  return vd{} + x;
}
inline vd vsqrt(vd a)
{
#if COSSERAT_BATCH_LANES == 4 && defined(__AVX__)
  return reinterpret_cast<vd>(_mm256_sqrt_pd(reinterpret_cast<__m256d>(a)));
#elif COSSERAT_BATCH_LANES == 2 && defined(__SSE2__)
  return reinterpret_cast<vd>(_mm_sqrt_pd(reinterpret_cast<__m128d>(a)));
#else
  vd r;
  for (int l = 0; l < lanes; ++l)
    r[l] = __builtin_sqrt(a[l]);
  return r;
#endif
}
inline vd pick(vm m, vd a, vd b)
{
  return m ? a : b;
}

void evaluate(const cosserat::dem::ContactBatchConstants& c,
              cosserat::dem::ContactBatch& b)
{
  // Pad to whole lanes with a touching contact that is harmless to compute.
  const int n = (b.n + lanes - 1) / lanes * lanes;
  for (int e = b.n; e < n; ++e)
  {
    b.dx[e] = 1, b.dy[e] = 0, b.dz[e] = 0, b.dist2[e] = 1, b.rs[e] = 2;
    b.ri[e] = 1, b.rj[e] = 1, b.mi[e] = 1, b.mj[e] = 1;
    b.vx[e] = b.vy[e] = b.vz[e] = 0;
    b.wix[e] = b.wiy[e] = b.wiz[e] = b.wjx[e] = b.wjy[e] = b.wjz[e] = 0;
    b.hx[e] = b.hy[e] = b.hz[e] = 0;
    b.delta[e] = 1e-3, b.ai[e] = 1, b.kto[e] = 0;
  }
  const vd zero = splat(0.0), one = splat(1.0), half = splat(0.5);
  for (int s = 0; s < n; s += lanes)
  {
    const vd wix = load(b.wix + s), wiy = load(b.wiy + s), wiz = load(b.wiz + s);
    const vd wjx = load(b.wjx + s), wjy = load(b.wjy + s), wjz = load(b.wjz + s);
    vd nx, ny, nz, delta, ai, aj, vijx, vijy, vijz, m_eff = zero, r_eff = zero;
    if (!b.walls)
    {
      const vd dx = load(b.dx + s), dy = load(b.dy + s), dz = load(b.dz + s);
      const vd rs = load(b.rs + s), ri = load(b.ri + s), rj = load(b.rj + s);
      const vd dist = vsqrt(load(b.dist2 + s));
      const vd inv = one / dist;
      nx = dx * inv, ny = dy * inv, nz = dz * inv;
      delta = rs - dist;
      ai = ri - half * delta, aj = rj - half * delta;
      // v_ij = (v_i - v_j) + a_i (n x w_i) + a_j (n x w_j)
      vijx = (load(b.vx + s) + (ny * wiz - nz * wiy) * ai) + (ny * wjz - nz * wjy) * aj;
      vijy = (load(b.vy + s) + (nz * wix - nx * wiz) * ai) + (nz * wjx - nx * wjz) * aj;
      vijz = (load(b.vz + s) + (nx * wiy - ny * wix) * ai) + (nx * wjy - ny * wjx) * aj;
      if (c.damped)
      {
        const vd mi = load(b.mi + s), mj = load(b.mj + s);
        m_eff = mi * mj / (mi + mj);
      }
      if (c.hertz)
        r_eff = ri * rj / rs;
    }
    else
    {
      // Walls: the normal, overlap, lever, v_ij, mass and radius of the
      // particle come from the gather (j is the wall: a_j = 0).
      nx = load(b.dx + s), ny = load(b.dy + s), nz = load(b.dz + s);
      delta = load(b.delta + s), ai = load(b.ai + s), aj = zero;
      vijx = load(b.vx + s), vijy = load(b.vy + s), vijz = load(b.vz + s);
      m_eff = load(b.mi + s), r_eff = load(b.ri + s);
    }
    const vd vn = ((zero + nx * vijx) + ny * vijy) + nz * vijz;
    vd k, f_el;
    if (c.hertz)
    {
      const vd k_hz = splat(c.hertz_prefactor) * vsqrt(r_eff);
      const vd sd = vsqrt(delta);
      f_el = k_hz * delta * sd;
      k = splat(1.5) * k_hz * sd;
    }
    else
    {
      k = splat(c.k_lin);
      f_el = k * delta;
    }
    const vd bn = c.damped ? splat(c.two_zeta) * vsqrt(m_eff * k) : zero;
    const vd fn = f_el - bn * vn;
    const vd fn_cap = pick(fn > zero, fn, zero);
    vd fx = nx * fn, fy = ny * fn, fz = nz * fn;
    vd tix = zero, tiy = zero, tiz = zero, tjx = zero, tjy = zero, tjz = zero;
    if (c.tangential)
    {
      const vd kt = splat(c.stiffness_ratio) * k;
      // The scalar kernel skips the spring where k_t = 0 (an overlap that
      // rounds to zero under Hertz).
      const vm active = kt > zero;
      const vd vtx = vijx - nx * vn, vty = vijy - ny * vn, vtz = vijz - nz * vn;
      const vd h0x = load(b.hx + s), h0y = load(b.hy + s), h0z = load(b.hz + s);
      vd hx = h0x, hy = h0y, hz = h0z;
      {
        // Remove the normal part and keep the length (rotate_into_plane).
        const vd l2 = ((zero + hx * hx) + hy * hy) + hz * hz;
        const vd sn = ((zero + hx * nx) + hy * ny) + hz * nz;
        const vd px = hx - nx * sn, py = hy - ny * sn, pz = hz - nz * sn;
        const vd l2n = ((zero + px * px) + py * py) + pz * pz;
        const vd fac = vsqrt(l2 / l2n);
        const vm keep = l2 == zero, rescale = l2n > zero;
        hx = pick(keep, hx, pick(rescale, px * fac, px));
        hy = pick(keep, hy, pick(rescale, py * fac, py));
        hz = pick(keep, hz, pick(rescale, pz * fac, pz));
      }
      {
        // Spin with the pair about the normal.
        const vd angle = splat(c.half_dt) * ((((zero + nx * wix) + ny * wiy) + nz * wiz) +
                                             (((zero + nx * wjx) + ny * wjy) + nz * wjz));
        const vm turn = angle != zero;
        const vd cs = one - half * angle * angle;
        const vd rx = hx * cs + (ny * hz - nz * hy) * angle;
        const vd ry = hy * cs + (nz * hx - nx * hz) * angle;
        const vd rz = hz * cs + (nx * hy - ny * hx) * angle;
        hx = pick(turn, rx, hx), hy = pick(turn, ry, hy), hz = pick(turn, rz, hz);
      }
      const vd kt0 = load(b.kto + s);
      if (c.incremental)
      {
        // The stored force kept where k_t grows, scaled where it falls.
        const vd f = pick(kt0 < kt, kt0 / kt, one);
        hx = hx * f, hy = hy * f, hz = hz * f;
      }
      const vd dt = splat(c.dt);
      hx = hx + vtx * dt, hy = hy + vty * dt, hz = hz + vtz * dt;
      const vd bt = (c.tangential_damping && c.damped)
                        ? splat(c.two_zeta) * vsqrt(m_eff * kt)
                        : zero;
      const vd mkt = -kt;
      vd ftx = hx * mkt - vtx * bt, fty = hy * mkt - vty * bt, ftz = hz * mkt - vtz * bt;
      const vd ft2 = ((zero + ftx * ftx) + fty * fty) + ftz * ftz;
      const vd cap = splat(c.friction) * fn_cap;
      const vm slide = ft2 > cap * cap;
      const vd scale = cap / vsqrt(ft2);
      const vd sx = ftx * scale, sy = fty * scale, sz = ftz * scale;
      const vd hs = splat(-1.0) / kt;
      hx = pick(slide, (sx + vtx * bt) * hs, hx);
      hy = pick(slide, (sy + vty * bt) * hs, hy);
      hz = pick(slide, (sz + vtz * bt) * hs, hz);
      ftx = pick(slide, sx, ftx), fty = pick(slide, sy, fty), ftz = pick(slide, sz, ftz);
      store(b.hx + s, pick(active, hx, h0x));
      store(b.hy + s, pick(active, hy, h0y));
      store(b.hz + s, pick(active, hz, h0z));
      if (c.incremental)
        store(b.kto + s, pick(active, kt, kt0));
      fx = pick(active, fx + ftx, fx);
      fy = pick(active, fy + fty, fy);
      fz = pick(active, fz + ftz, fz);
      // n x f_t, times -a_i and -a_j
      const vd cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz,
               cz = nx * fty - ny * ftx;
      const vd mai = -ai, maj = -aj;
      tix = pick(active, cx * mai, zero), tiy = pick(active, cy * mai, zero);
      tiz = pick(active, cz * mai, zero);
      tjx = pick(active, cx * maj, zero), tjy = pick(active, cy * maj, zero);
      tjz = pick(active, cz * maj, zero);
    }
    store(b.fx + s, fx), store(b.fy + s, fy), store(b.fz + s, fz), store(b.fn + s, fn);
    store(b.k + s, k), store(b.bn + s, bn);
    store(b.tix + s, tix), store(b.tiy + s, tiy), store(b.tiz + s, tiz);
    store(b.tjx + s, tjx), store(b.tjy + s, tjy), store(b.tjz + s, tjz);
  }
}
} // namespace
