/* binning_threads.c - lesson 04's build on several threads: subtrees as tasks.
 *
 * The nodes of a subtree are found only by building it, so two threads cannot
 * simply take "the next free slot" of one array without locking it, and would then
 * number the nodes in whichever order they happened to run. Instead each task
 * knows where its descendants go: a subtree of n triangles has at most 2n-2 of
 * them, so a node's children take the first two slots of its range and each child
 * gets a range of its own (binned_split_task). Threads then write disjoint slots,
 * and the triangles (prim_refs) of disjoint ranges, without talking to each other.
 *
 * Ranges that were not filled leave gaps. The one-thread build allocates a node's
 * two children, then everything below kids[0], then everything below kids[1]:
 * exactly the reserved layout without its gaps. compact() closes them, so the
 * result is the one-thread tree, byte for byte (tests/test_04_binning.c checks).
 *
 * Work is shared through a pool: a thread keeps building its task depth first,
 * and puts the child it would build second (kids[1], the larger), when it has at
 * least SHARE_MIN triangles, into the pool for whoever is idle. The first split
 * (the root's binning, N triangles on one thread) is the part that cannot be
 * shared. */
#include <assert.h>
#include <pthread.h>
#include <stdlib.h>
#include "binning.h"

typedef struct {
    pthread_mutex_t lock;
    pthread_cond_t wake;
    binned_task *tasks;         /* at most N / SHARE_MIN + 1 at a time: they are disjoint */
    uint32_t n;
    int busy;                   /* threads building a task */
} pool;

static void share(binned_build *B, binned_task t)
{
    pool *P = B->pool;
    pthread_mutex_lock(&P->lock);
    P->tasks[P->n++] = t;
    pthread_cond_signal(&P->wake);
    pthread_mutex_unlock(&P->lock);
}

typedef struct {
    binned_build *B;
    const mesh *m;
    prim_ref *refs;
    uint32_t *idx;
    int id, threads;
    box4 bounds, cbounds;
    uint32_t deepest;           /* task_worker: the deepest level of the nodes it made */
} worker;

/* Run fn on every worker, worker 0 on this thread. A thread that cannot be started
 * leaves its share to this one: the result never depends on it. */
static void run_workers(worker *w, int threads, void *(*fn)(void *))
{
    pthread_t tid[THREADS_MAX];
    int started[THREADS_MAX] = { 0 };
    for (int i = 1; i < threads; i++) started[i] = pthread_create(&tid[i], NULL, fn, &w[i]) == 0;
    fn(&w[0]);
    for (int i = 1; i < threads; i++) {
        if (started[i]) pthread_join(tid[i], NULL);
        else fn(&w[i]);
    }
}

static void *refs_worker(void *arg)
{
    worker *w = arg;
    uint32_t n = w->m->count;
    refs_make(w->m, w->refs, w->idx, (uint32_t)((uint64_t)n * w->id / w->threads),
              (uint32_t)((uint64_t)n * (w->id + 1) / w->threads), &w->bounds, &w->cbounds);
    return NULL;
}

void refs_make_threads(const mesh *m, prim_ref *refs, uint32_t *idx, int threads, box4 *bounds, box4 *cbounds)
{
    worker w[THREADS_MAX];
    for (int i = 0; i < threads; i++) { w[i].m = m; w[i].refs = refs; w[i].idx = idx; w[i].id = i; w[i].threads = threads; }
    run_workers(w, threads, refs_worker);
    *bounds = *cbounds = box4_empty();
    for (int i = 0; i < threads; i++) {
        *bounds = box4_union(*bounds, &w[i].bounds);
        *cbounds = box4_union(*cbounds, &w[i].cbounds);
    }
}

static void *task_worker(void *arg)
{
    worker *w = arg;
    pool *P = w->B->pool;
    bin_set bins;                               /* 28 KB of this thread's stack */
    bin_set_clear(&bins);
    w->deepest = 0;
    pthread_mutex_lock(&P->lock);
    for (;;) {
        while (P->n == 0 && P->busy > 0) pthread_cond_wait(&P->wake, &P->lock);
        if (P->n == 0) break;                   /* nothing queued and nobody working */
        binned_task t = P->tasks[--P->n];
        P->busy++;
        pthread_mutex_unlock(&P->lock);
        uint32_t d = binned_build_subtree(w->B, t, &bins);
        if (d > w->deepest) w->deepest = d;
        pthread_mutex_lock(&P->lock);
        if (--P->busy == 0 && P->n == 0) pthread_cond_broadcast(&P->wake);
    }
    pthread_mutex_unlock(&P->lock);
    return NULL;
}

/* Close the gaps of the reserved layout: visit the pairs of children in the order
 * the one-thread build allocates them, which is increasing slot order, and move
 * each pair down to the next free slots. A slot is only overwritten once
 * everything before it has been read. The pair visited first is that of the child
 * whose own pair comes first; the other waits on the stack, beside a child of at
 * most half its parent's size, so the stack stays below log2(N) entries. */
static uint32_t compact(bvh_node *nodes)
{
    struct { uint32_t pair, parent; } stack[64];
    uint32_t used = 1;
    int sp = 0;
    if (nodes[0].tri_count == 0) { stack[0].pair = nodes[0].left_first; stack[0].parent = 0; sp = 1; }
    while (sp > 0) {
        sp--;
        uint32_t pair = stack[sp].pair, parent = stack[sp].parent;
        bvh_node c[2] = { nodes[pair], nodes[pair + 1] };
        nodes[parent].left_first = used;
        nodes[used] = c[0];
        nodes[used + 1] = c[1];
        int inner0 = c[0].tri_count == 0, inner1 = c[1].tri_count == 0;
        int first = inner0 && (!inner1 || c[0].left_first < c[1].left_first) ? 0 : 1;
        for (int q = 1; q >= 0; q--) {          /* the later one goes on the stack first */
            int i = q ? 1 - first : first;
            if (c[i].tri_count != 0) continue;
            assert(sp < 64);
            stack[sp].pair = c[i].left_first;
            stack[sp].parent = used + (uint32_t)i;
            sp++;
        }
        used += 2;
    }
    return used;
}

uint32_t binned_build_threads(binned_build *B, binned_task root, int threads)
{
    pool P;
    uint32_t n = B->b->nodes[root.node].tri_count;
    P.tasks = malloc(((size_t)n / SHARE_MIN + 2) * sizeof *P.tasks);
    if (!P.tasks) {                             /* no pool: build on this thread */
        bin_set bins;
        bin_set_clear(&bins);
        return binned_build_subtree(B, root, &bins);
    }
    pthread_mutex_init(&P.lock, NULL);
    pthread_cond_init(&P.wake, NULL);
    P.n = 0;
    P.busy = 0;
    P.tasks[P.n++] = root;
    B->pool = &P;
    B->share = share;
    worker w[THREADS_MAX];
    for (int i = 0; i < threads; i++) { w[i].B = B; w[i].id = i; w[i].threads = threads; }
    run_workers(w, threads, task_worker);
    pthread_mutex_destroy(&P.lock);
    pthread_cond_destroy(&P.wake);
    free(P.tasks);
    B->b->nodes_used = compact(B->b->nodes);
    B->share = NULL;
    B->pool = NULL;
    uint32_t deepest = 0;
    for (int i = 0; i < threads; i++) if (w[i].deepest > deepest) deepest = w[i].deepest;
    return deepest;
}

/* Kept out of binning.c, which holds the lesson's idea; it counts this file's
 * task pool and every thread's bins too. */
size_t build_binned_peak_bytes(uint32_t n, int threads)
{
    size_t nodes = n > 0 ? 2 * (size_t)n : 2, tris = n > 0 ? n : 1;     /* 2N-1, and bvh_alloc's pad */
    if (n < THREADS_MIN_TRIS) threads = 1;
    size_t pool = threads > 1 ? ((size_t)n / SHARE_MIN + 2) * sizeof(binned_task) : 0;
    /* The three big blocks as bvh_alloc_large takes them (whole huge pages). */
    return bvh_large_bytes(nodes * sizeof(bvh_node)) + bvh_large_bytes(tris * sizeof(uint32_t)) +
           bvh_large_bytes(tris * sizeof(prim_ref)) + (size_t)threads * sizeof(bin_set) + pool;
}
