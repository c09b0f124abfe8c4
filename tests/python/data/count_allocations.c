/* A malloc counter preloaded into the interpreter (LD_PRELOAD) by test_allocations.py: every allocation
 * call of the process (malloc, calloc, realloc, posix_memalign, aligned_alloc, memalign) is counted, then
 * forwarded to glibc's own implementation. vs_allocations() reads the count. */
#include <errno.h>
#include <stddef.h>

extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void *__libc_memalign(size_t, size_t);

static unsigned long count;

static void tick(void) { __atomic_fetch_add(&count, 1, __ATOMIC_RELAXED); }

unsigned long vs_allocations(void) { return __atomic_load_n(&count, __ATOMIC_RELAXED); }

void *malloc(size_t size) { tick(); return __libc_malloc(size); }
void *calloc(size_t n, size_t size) { tick(); return __libc_calloc(n, size); }
void *realloc(void *p, size_t size) { tick(); return __libc_realloc(p, size); }
void *memalign(size_t align, size_t size) { tick(); return __libc_memalign(align, size); }
void *aligned_alloc(size_t align, size_t size) { tick(); return __libc_memalign(align, size); }
int posix_memalign(void **out, size_t align, size_t size) {
    tick();
    void *p = __libc_memalign(align, size);
    if (!p) return ENOMEM;
    *out = p;
    return 0;
}
