/* annotate.h - telling thread checkers about synchronisation they cannot see (internal).
 *
 * Helgrind knows mutexes and condition variables, not C11 atomics: where a spin path
 * synchronises by an atomic alone, say so (client requests: a few no-op instructions
 * outside valgrind; nothing at all without valgrind's headers). */
#ifndef VT_COMMON_ANNOTATE_H
#define VT_COMMON_ANNOTATE_H

#if defined(__has_include)
#if __has_include(<valgrind/helgrind.h>)
#include <valgrind/helgrind.h>
#define VT__HAPPENS_BEFORE(a) ANNOTATE_HAPPENS_BEFORE(a)
#define VT__HAPPENS_AFTER(a) ANNOTATE_HAPPENS_AFTER(a)
#define VT__ATOMIC_VARIABLE(a, len) VALGRIND_HG_DISABLE_CHECKING(a, len) /* not a race */
#endif
#endif
#ifndef VT__HAPPENS_BEFORE
#define VT__HAPPENS_BEFORE(a) ((void)0)
#define VT__HAPPENS_AFTER(a) ((void)0)
#define VT__ATOMIC_VARIABLE(a, len) ((void)0)
#endif

#endif
