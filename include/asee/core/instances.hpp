// SPDX-License-Identifier: MIT
// Precompiled instances, opt-in. Linking the installed target asee::instances (a small static
// library) defines ASEE_USE_INSTANCES for the consumer: the heaviest pieces of the default
// pipeline and session, the tip estimator's surface fits (its 9x9 generalized eigenproblem),
// the joint guard for double and ScanSession's member functions, are then compiled once, into
// that library, and a consumer's translation unit sees only their declarations (most of the
// compile time of a file that runs Pipeline<> or a ScanSession: docs/performance.md). Without
// it (asee::asee alone) every header stays self-contained.
//
//   ASEE_INSTANCE_INLINE  `inline` header-only; nothing when the bodies live in the library.
//   ASEE_INSTANCE_BODIES  1 where the bodies are compiled: header-only, and the library's own
//                         source (cmake/instances.cpp, which defines ASEE_BUILDING_INSTANCES).
//   ASEE_EXTERN_INSTANCES 1 in a consumer of the library: heavy templates are declared extern.
//
// The library is built with the package's flags: a consumer that changes Eigen's alignment
// (-march=..., EIGEN_MAX_ALIGN_BYTES) must not link it.
#pragma once

#if defined(ASEE_USE_INSTANCES)
#define ASEE_INSTANCE_INLINE
#else
#define ASEE_INSTANCE_INLINE inline
#endif

#if !defined(ASEE_USE_INSTANCES) || defined(ASEE_BUILDING_INSTANCES)
#define ASEE_INSTANCE_BODIES 1
#define ASEE_EXTERN_INSTANCES 0
#else
#define ASEE_INSTANCE_BODIES 0
#define ASEE_EXTERN_INSTANCES 1
#endif
