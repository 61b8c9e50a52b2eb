/* The plain C loops the host bench (benches/c_loop.rs) times the kernel against: the same
 * physics in the same order, so the results are the kernel's bit for bit (the bench checks),
 * and nothing else: no index checks, no divergence check, no load visitors. Compiled by
 * build.rs with gcc -O3 -ffp-contract=off -fno-math-errno (and -march=native when Rust is
 * built with target-cpu=native): no fused multiply-adds, sqrtf inline. */
#include <math.h>
#include <stddef.h>
#include <stdint.h>

typedef struct { uint16_t i, j; float rest, k, c; } spring;
typedef struct { float x, y, z; } vec3;

static void forces(const spring *s, size_t springs, const vec3 *x, const vec3 *v, vec3 *f,
                   const float *m, size_t nodes, vec3 g)
{
    for (size_t n = 0; n < nodes; n++) {
        f[n].x = g.x * m[n];
        f[n].y = g.y * m[n];
        f[n].z = g.z * m[n];
    }
    for (size_t k = 0; k < springs; k++) {
        const spring *p = &s[k];
        vec3 d = { x[p->j].x - x[p->i].x, x[p->j].y - x[p->i].y, x[p->j].z - x[p->i].z };
        vec3 w = { v[p->j].x - v[p->i].x, v[p->j].y - v[p->i].y, v[p->j].z - v[p->i].z };
        float l = sqrtf(d.x * d.x + d.y * d.y + d.z * d.z);
        float inv = 1.0f / (l + 1.0e-20f);
        vec3 u = { d.x * inv, d.y * inv, d.z * inv };
        float mag = p->k * (l - p->rest) + p->c * (w.x * u.x + w.y * u.y + w.z * u.z);
        vec3 F = { u.x * mag, u.y * mag, u.z * mag };
        f[p->i].x += F.x; f[p->i].y += F.y; f[p->i].z += F.z;
        f[p->j].x -= F.x; f[p->j].y -= F.y; f[p->j].z -= F.z;
    }
}

/* v += f (w dt), then x += v b. */
static void kick_drift(vec3 *x, vec3 *v, const vec3 *f, const float *w, size_t nodes,
                       float dt, float b)
{
    for (size_t n = 0; n < nodes; n++) {
        float s = w[n] * dt;
        v[n].x = v[n].x + f[n].x * s;
        v[n].y = v[n].y + f[n].y * s;
        v[n].z = v[n].z + f[n].z * s;
        x[n].x = x[n].x + v[n].x * b;
        x[n].y = x[n].y + v[n].y * b;
        x[n].z = x[n].z + v[n].z * b;
    }
}

void c_semi_implicit_euler(const spring *s, size_t springs, vec3 *x, vec3 *v, vec3 *f,
                           const float *m, const float *w, size_t nodes, vec3 g, float dt)
{
    forces(s, springs, x, v, f, m, nodes, g);
    kick_drift(x, v, f, w, nodes, dt, dt);
}

void c_position_verlet(const spring *s, size_t springs, vec3 *x, vec3 *v, vec3 *f,
                       const float *m, const float *w, size_t nodes, vec3 g, float dt)
{
    float half = 0.5f * dt;
    for (size_t n = 0; n < nodes; n++) {
        x[n].x = x[n].x + v[n].x * half;
        x[n].y = x[n].y + v[n].y * half;
        x[n].z = x[n].z + v[n].z * half;
    }
    forces(s, springs, x, v, f, m, nodes, g);
    kick_drift(x, v, f, w, nodes, dt, half);
}
