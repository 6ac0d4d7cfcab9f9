/* Client requests of the flopgrind Valgrind tool (flopgrind.c). Without Valgrind they cost a few
 * instructions and do nothing; without Valgrind's headers they are empty and
 * FLOPGRIND_AVAILABLE is 0. */
#ifndef UVMS_FLOPGRIND_H
#define UVMS_FLOPGRIND_H

#if defined(__has_include)
#if __has_include(<valgrind/valgrind.h>)
#include <valgrind/valgrind.h>
#define FLOPGRIND_AVAILABLE 1
#endif
#endif

#ifndef FLOPGRIND_AVAILABLE
#define FLOPGRIND_AVAILABLE 0
#define FLOPGRIND_START() ((void)0)
#define FLOPGRIND_STOP(label, iterations) ((void)(label), (void)(iterations))
#else
enum { FLOPGRIND_USERREQ_START = VG_USERREQ_TOOL_BASE('F', 'G'), FLOPGRIND_USERREQ_STOP };
/* Snapshot the counters. */
#define FLOPGRIND_START() VALGRIND_DO_CLIENT_REQUEST_STMT(FLOPGRIND_USERREQ_START, 0, 0, 0, 0, 0)
/* Print the counts since the last FLOPGRIND_START, labelled, for `iterations` repetitions. */
#define FLOPGRIND_STOP(label, iterations) \
  VALGRIND_DO_CLIENT_REQUEST_STMT(FLOPGRIND_USERREQ_STOP, (label), (iterations), 0, 0, 0)
#endif

#endif
