/* pympm C core: public header.  The declarations live in mpm_api.h, which
 * cffi reads as it is; this wrapper adds the include guard and C++ linkage. */
#ifndef MPM_H
#define MPM_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#include "mpm_api.h"

#ifdef __cplusplus
}
#endif

#endif /* MPM_H */
