/* binning_refs.c - lesson 04's working data: the prim_refs, and the bins.
 *
 * Before the first node is binned, every triangle's box and centroid are copied out
 * of the mesh into a prim_ref (binning.h says why); the same pass gives the root its
 * step 1 (the bounds of the boxes) and step 2 (the bounds of the centroids). A
 * node's own steps 1 to 6 are in binning.c; a node whose centroids coincide is
 * binned by its boxes' lower corners, which refs_key_corners puts in their place. */
#include <string.h>
#include "binning.h"

void refs_make(const mesh *m, prim_ref *refs, uint32_t *idx, uint32_t from, uint32_t to, box4 *bounds,
               box4 *cbounds)
{
    box4 all = box4_empty(), call = box4_empty();
    for (uint32_t i = from; i < to; i++) {
        const tri *t = &m->tris[i];
        prim_ref r = {
            { { f_min(f_min(t->v0.x, t->v1.x), t->v2.x), f_min(f_min(t->v0.y, t->v1.y), t->v2.y),
                f_min(f_min(t->v0.z, t->v1.z), t->v2.z), 0.0f },
              { f_max(f_max(t->v0.x, t->v1.x), t->v2.x), f_max(f_max(t->v0.y, t->v1.y), t->v2.y),
                f_max(f_max(t->v0.z, t->v1.z), t->v2.z), 0.0f } },
            { m->centroids[i].x, m->centroids[i].y, m->centroids[i].z, 0.0f }
        };
        refs[i] = r;
        idx[i] = i;
        all = box4_union(all, &r.box);        /* step 1: spatial bounds */
        call = box4_add_point(call, r.c);     /* step 2: centroid bounds */
    }
    *bounds = all;
    *cbounds = call;
}

void bin_set_clear(bin_set *bins)
{
    /* Two plain loops, on purpose: gcc 12.2 -O2 deletes calls to the natural
     * nested loop that clears box[a][j] and count[a][j] together (its vectorized
     * stores lose track of `bins`, and the function is taken for one without side
     * effects; reproduced with just this struct, that loop and a reader). */
    box4 empty = box4_empty();
    for (int e = 0; e < 3 * BINS_MAX; e++) bins->box[e / BINS_MAX][e % BINS_MAX] = empty;
    memset(bins->count, 0, sizeof bins->count);
}

int refs_key_corners(prim_ref *refs, uint32_t count, box4 *kb)
{
    /* The boxes' lower corners have no extent either: the boxes are the same box
     * (centre and lower corner fix the upper one, up to the centre's rounding),
     * and no plane can part them. */
    box4 b = box4_empty();
    for (uint32_t i = 0; i < count; i++) b = box4_add_point(b, refs[i].box.lo);
    if (!(b.hi[0] > b.lo[0] || b.hi[1] > b.lo[1] || b.hi[2] > b.lo[2])) return 0;
    for (uint32_t i = 0; i < count; i++) memcpy(refs[i].c, refs[i].box.lo, sizeof refs[i].c);
    *kb = b;
    return 1;
}
