/* Scheduling of the particle passes: the 2 x 2 colouring of the tiles,
 * each thread's share of a colour, batches of a tile's particles, and the
 * deterministic merge of particle faults.  No physics here: the kernels
 * the loops call are in transfer.h (stencil forms) and constitutive.h. */
#ifndef MPM_SCHEDULE_H
#define MPM_SCHEDULE_H

#include "mpm_internal.h"

#ifdef _OPENMP
#include <omp.h>
#endif

/* This thread's share [*k0, *k1) of colour c's tile list: contiguous
 * runs of tiles holding equal numbers of particles (cprefix, from the tile
 * sort).  Contiguous shares keep a thread's particles and nodes together
 * in memory (faster than tile-by-tile dynamic scheduling:
 * docs/MEASUREMENTS.md). */
static inline void mpm_colour_share(const mpm_sim *s, int c, int64_t *k0, int64_t *k1)
{
#ifdef _OPENMP
    const int64_t T = omp_get_num_threads(), me = omp_get_thread_num();
#else
    const int64_t T = 1, me = 0;
#endif
    const int64_t *pre = s->cprefix[c], n = s->n_ctiles[c];
    int64_t b[2];
    for (int e = 0; e < 2; e++) {
        /* first tile whose particles start at or after the share's target */
        const int64_t target = pre[n] * (me + e) / T;
        int64_t lo = 0, hi = n;
        while (lo < hi) {
            const int64_t mid = lo + (hi - lo) / 2;
            if (pre[mid] < target) lo = mid + 1;
            else hi = mid;
        }
        b[e] = lo;
    }
    *k0 = b[0];
    *k1 = me == T - 1 ? n : b[1];
}

/* Visit the particles tile by tile, in the 2 x 2 colour order: within one
 * colour no two tiles write the same node, so tiles run on different
 * threads without atomics, and every node receives its contributions in
 * the same order (colour, tile, particle index) for any thread count.
 * Must run inside a parallel region; `p` is the particle in the body. */
#define MPM_FOR_COLOURED_TILES(s, ...)                                               \
    for (int c_ = 0; c_ < 4; c_++) {                                                \
        int64_t k0_, k1_;                                                           \
        mpm_colour_share(s, c_, &k0_, &k1_);                                        \
        for (int64_t k_ = k0_; k_ < k1_; k_++) {                                    \
            const int64_t t_ = (s)->ctiles[c_][k_];                                 \
            __VA_ARGS__                                                             \
        }                                                                           \
        _Pragma("omp barrier")                                                      \
    }
#define MPM_FOR_COLOURED(s, ...)                                                     \
    MPM_FOR_COLOURED_TILES(s, {                                                     \
        for (int64_t q_ = (s)->tile_start[t_]; q_ < (s)->tile_start[t_ + 1]; q_++) { \
            const int64_t p = (s)->perm[q_];                                        \
            __VA_ARGS__                                                             \
        }                                                                           \
    })

/* The particle loops of a pass with the kernel fn(s, p, args..., W, K)
 * inside, one loop per stencil shape (MPM_SWITCH_STENCIL(s,
 * MPM_COLOURED_LOOP, s, fn, args...)): the shape is chosen once per pass,
 * not per particle.  MPM_COLOURED_LOOP scatters in the coloured tile order,
 * MPM_PARTICLE_LOOP visits the particles in index order (no scatter).  Both
 * must run inside a parallel region. */
#define MPM_COLOURED_LOOP(s, fn, ...) MPM_FOR_COLOURED(s, { fn(s, p, __VA_ARGS__); })
/* As MPM_COLOURED_LOOP, for a kernel fn(s, q0, q1, args..., W, K) that takes
 * the particles perm[q0 .. q1) of one tile, at most MPM_BATCH at a time. */
#define MPM_BATCH 64
#define MPM_COLOURED_BATCH(s, fn, ...)                                               \
    MPM_FOR_COLOURED_TILES(s, {                                                     \
        const int64_t e_ = (s)->tile_start[t_ + 1];                                 \
        for (int64_t q_ = (s)->tile_start[t_]; q_ < e_; q_ += MPM_BATCH)             \
            fn(s, q_, q_ + MPM_BATCH < e_ ? q_ + MPM_BATCH : e_, __VA_ARGS__);       \
    })
#define MPM_PARTICLE_LOOP(s, fn, ...)                                   \
    do {                                                                \
        const int64_t np_ = (s)->p.n;                                   \
        _Pragma("omp for schedule(static)")                             \
        for (int64_t p = 0; p < np_; p++) fn(s, p, __VA_ARGS__);       \
    } while (0)

/* Threads of the coloured loops: one when a stencil reaches too far. */
#define MPM_COLOUR_THREADS(s) ((s)->serial ? 1 : (s)->nthreads)

/* Keep the fault of the lowest particle index (deterministic). */
static inline void mpm_fault_merge(mpm_fault *into, mpm_fault f)
{
    if (f.p >= 0 && (into->p < 0 || f.p < into->p)) *into = f;
}

#endif /* MPM_SCHEDULE_H */
